"""Run a fatigue-fmi sweep plan on a Dask cluster.

The harness expands the plan (``harness sweep --list``), prepares the sweep folder and, at the
end, assembles ``points.csv`` and the map from the points' rows (``--collect``); each point
is run on a Dask worker by ``harness sweep --points ID``. The folder must be on a file system
every worker sees (as on a Slurm or PBS cluster's shared home or scratch). The result is the
``points.csv`` that ``harness sweep`` writes for the same plan.
"""

from .sweep import run_sweep, main

__all__ = ["run_sweep", "main"]
