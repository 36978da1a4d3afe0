"""``python -m fatigue_sweep PLAN.toml --out DIR (--local N | --scheduler ADDRESS)``."""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

# A point whose worker dies is run once more; a second death reports it failed. Dask counts a
# worker's death against every task the scheduler had given it ("suspicious" tasks): with one
# allowed failure the first death reschedules the point, the second raises KilledWorker. A
# worker saturation of 1 gives a single-threaded worker one point at a time, so a death counts
# against the point it was running only, not one queued behind it.
SCHEDULER_CONFIG = {
    "distributed.scheduler.allowed-failures": 1,
    "distributed.scheduler.worker-saturation": 1.0,
}

# Test seam: comma-separated point ids whose worker process exits while running them, once
# ("ID") or on every attempt ("ID:always"). Never set outside the tests.
KILL_ENV = "FATIGUE_SWEEP_KILL_WORKER"


def default_harness() -> str:
    """The harness binary: $FATIGUE_HARNESS, the repository's release build, or PATH's."""
    if os.environ.get("FATIGUE_HARNESS"):
        return os.environ["FATIGUE_HARNESS"]
    built = Path(__file__).resolve().parents[2] / "target" / "release" / "harness"
    if built.is_file():
        return str(built)
    found = shutil.which("harness")
    if found:
        return found
    raise SystemExit("fatigue_sweep: no harness binary (build it: cargo build --release -p harness, or set FATIGUE_HARNESS)")


def harness_args(harness: str, plan: Path, out: Path, fmu_dir: str | None) -> list[str]:
    args = [harness, "sweep", "--quiet", "--plan", str(plan), "--out", str(out)]
    if fmu_dir:
        args += ["--fmu-dir", fmu_dir]
    return args


def _maybe_die(point: int, out: Path) -> None:
    """The test seam: exit this worker process while it runs `point`."""
    spec = os.environ.get(KILL_ENV, "")
    for item in filter(None, spec.split(",")):
        ident, _, mode = item.partition(":")
        if int(ident) != point:
            continue
        marker = out / f".killed-{point}"
        if mode == "always" or not marker.exists():
            marker.touch()
            os._exit(1)


def run_point(harness: str, plan: str, out: str, fmu_dir: str | None, point: int) -> str:
    """On a worker: run one point with the harness and return its row (JSON text)."""
    out_dir = Path(out)
    _maybe_die(point, out_dir)
    args = harness_args(harness, Path(plan), out_dir, fmu_dir) + ["--jobs", "1", "--points", str(point)]
    done = subprocess.run(args, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(done.stderr.strip() or f"harness exited with {done.returncode}")
    return (out_dir / "points" / f"{point}.json").read_text()


def failed_row(listed: dict, error: str) -> dict:
    """The row of a point that could not be run on the cluster (the harness's row format)."""
    return {
        "point": listed["point"],
        "axes": listed["axes"],
        "status": "error",
        "verdict": "error",
        "iso12108_pass": False,
        "cycles_evaluated": 0,
        "cycles_failed": 0,
        "max_peak_error_pct": None,
        "max_range_error_pct": None,
        "final_K_sp": None,
        "final_K_sp_hat": None,
        "stop_reason": None,
        "error": error,
        "steps": 0,
        "wall_s": 0.0,
    }


def write_row(out: Path, row: dict) -> None:
    """Write a row whole, as the harness does: a temporary file, then renamed."""
    path = out / "points" / f"{row['point']}.json"
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(row))
    os.replace(tmp, path)


def run_sweep(plan: Path, out: Path, client, harness: str | None = None, fmu_dir: str | None = None,
              resume: bool = False, log=print) -> Path:
    """Run `plan`'s points on the Dask `client`'s cluster into `out`; return points.csv."""
    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    harness = harness or default_harness()
    plan, out = plan.resolve(), out.resolve()
    base = harness_args(harness, plan, out, fmu_dir)
    listed = subprocess.run(base + ["--list"], capture_output=True, text=True)
    if listed.returncode != 0:
        raise SystemExit(listed.stderr.strip())
    points = [json.loads(line) for line in listed.stdout.splitlines() if line.strip()]
    prepare = base + ["--prepare"] + (["--resume"] if resume else [])
    prepared = subprocess.run(prepare, capture_output=True, text=True)
    if prepared.returncode != 0:
        raise SystemExit(prepared.stderr.strip())
    todo = [p for p in points if not (out / "points" / f"{p['point']}.json").exists()]
    log(f"fatigue_sweep: {len(points)} points, {len(points) - len(todo)} finished before, "
        f"{len(todo)} to run on {len(client.scheduler_info()['workers'])} workers")
    started = time.monotonic()
    futures = {
        client.submit(run_point, harness, str(plan), str(out), fmu_dir, p["point"], pure=False): p
        for p in todo
    }
    done = failed = 0
    for future in as_completed(futures):
        listed_point = futures[future]
        try:
            future.result()
        except KilledWorker:
            failed += 1
            write_row(out, failed_row(listed_point, "the Dask worker running this point died twice"))
        except Exception as e:  # the harness refused the point: its message is the error
            failed += 1
            write_row(out, failed_row(listed_point, f"on the Dask worker: {e}"))
        done += 1
        if done % 10 == 0 or done == len(todo):
            elapsed = time.monotonic() - started
            left = elapsed / done * (len(todo) - done)
            log(f"fatigue_sweep: {done}/{len(todo)} points, {failed} could not run, {left:.0f} s left")
    collected = subprocess.run(base + ["--collect"], capture_output=True, text=True)
    if collected.returncode != 0:
        raise SystemExit(collected.stderr.strip())
    log(collected.stdout.strip())
    return out / "points.csv"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m fatigue_sweep",
        description="Run a harness sweep plan's points on a Dask cluster; writes the points.csv harness sweep writes.")
    parser.add_argument("plan", type=Path, help="the sweep plan (TOML)")
    parser.add_argument("--out", type=Path, required=True, help="the sweep folder (on a file system every worker sees)")
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--local", type=int, metavar="N", help="start a LocalCluster of N single-threaded workers")
    where.add_argument("--scheduler", metavar="ADDRESS", help="connect to this Dask scheduler (tcp://host:8786)")
    parser.add_argument("--harness", help="the harness binary [default: target/release/harness, or PATH]")
    parser.add_argument("--fmu-dir", help="folder with the .fmu files [default: the harness's]")
    parser.add_argument("--resume", action="store_true", help="keep the points an earlier run finished in --out")
    args = parser.parse_args(argv)
    if args.local is not None and args.local < 1:
        parser.error("--local N needs N >= 1")

    import dask
    from distributed import Client, LocalCluster

    with dask.config.set(SCHEDULER_CONFIG):
        if args.local is not None:
            cluster = LocalCluster(n_workers=args.local, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            client = Client(cluster)
        else:
            cluster = None
            client = Client(args.scheduler)
        try:
            points = run_sweep(args.plan, args.out, client, harness=args.harness,
                               fmu_dir=args.fmu_dir, resume=args.resume)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    print(points)
    return 0


if __name__ == "__main__":
    sys.exit(main())
