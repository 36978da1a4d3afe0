"""The Dask entry point: a plan run on a 2-worker LocalCluster writes the points.csv that
`harness sweep` writes, value for value (wall time aside), and a point whose worker dies is
run once more, then reported failed."""

import csv
import os
import subprocess
import sys

import pytest

from conftest import FMU_DIR, ROOT

PLAN = """
[axes]
"controller.kappa_p" = [30.0, 60.0]
"run.plant" = ["hydraulic", "dc-motor", "linear-motor"]
"run.estimator" = [true, false]
"run.cycles" = [10]
"""


def rows(path):
    """points.csv by row, without wall_s (no two runs share it)."""
    with open(path, newline="") as f:
        table = list(csv.DictReader(f))
    for row in table:
        del row["wall_s"]
    return table


def dask_sweep(plan, out, env=None):
    return subprocess.run(
        [sys.executable, "-m", "fatigue_sweep", str(plan), "--out", str(out), "--local", "2",
         "--fmu-dir", str(FMU_DIR)],
        capture_output=True, text=True, cwd=ROOT, env={**os.environ, **(env or {})}, timeout=600)


@pytest.fixture(scope="module")
def harness_points(tmp_path_factory, harness_binary):
    folder = tmp_path_factory.mktemp("sweep")
    plan = folder / "plan.toml"
    plan.write_text(PLAN)
    done = subprocess.run(
        [str(harness_binary), "sweep", "--quiet", "--jobs", "2", "--plan", str(plan), "--out",
         str(folder / "harness"), "--fmu-dir", str(FMU_DIR)],
        capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return plan, rows(folder / "harness" / "points.csv")


def test_a_dask_sweep_writes_the_points_csv_harness_sweep_writes(harness_points, tmp_path):
    plan, expected = harness_points
    done = dask_sweep(plan, tmp_path / "dask")
    assert done.returncode == 0, done.stderr
    got = rows(tmp_path / "dask" / "points.csv")
    assert got == expected
    assert len(got) == 12 and all(r["status"] == "completed" for r in got)


def test_a_point_whose_worker_dies_is_retried_once_then_reported_failed(harness_points, tmp_path):
    plan, expected = harness_points
    # Point 3's worker dies on the first attempt only; point 5's on every attempt.
    done = dask_sweep(plan, tmp_path / "dask", env={"FATIGUE_SWEEP_KILL_WORKER": "3,5:always"})
    assert done.returncode == 0, done.stderr
    got = rows(tmp_path / "dask" / "points.csv")
    assert (tmp_path / "dask" / ".killed-3").exists()
    assert got[3] == expected[3]
    assert got[5]["status"] == "error"
    assert "died twice" in got[5]["error"]
    assert [r for k, r in enumerate(got) if k != 5] == [r for k, r in enumerate(expected) if k != 5]
