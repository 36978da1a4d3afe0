"""The same FMUs and the same scenario (the paper's Fig. 3 on the servo-hydraulic machine,
200 s at 1 ms) in the masters a user would otherwise pick, in one run: the harness, a hand
loop over fmpy's FMU2Slave (the example of docs/interop.md), fmpy's simulate_ssp and libcosim
(libcosimpy) on the SSP archive `harness export-ssp` writes. Prints the wall time, µs per
coupled step and each master's time over the harness's.

Usage: .venv/bin/python scripts/bench_masters.py [--seconds S]   (after `harness package`)
"""

import argparse
import json
import pathlib
import resource
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
HARNESS = ROOT / "target" / "release" / "harness"
FMU_DIR = ROOT / "target" / "fmu"
STEP = 1e-3


def harness_run(out: pathlib.Path, seconds: float, *extra: str) -> tuple[float, float]:
    """The harness end to end (process start, FMU loading, every observer, files): wall time
    and CPU time (user + system, of all its threads: results.csv is printed on one of its
    own)."""
    def cpu() -> float:
        usage = resource.getrusage(resource.RUSAGE_CHILDREN)
        return usage.ru_utime + usage.ru_stime

    started, cpu_before = time.perf_counter(), cpu()
    subprocess.run(
        [str(HARNESS), "run", "--quiet", "--no-figure", "--stop-time", str(seconds), "--out", str(out),
         *extra],
        check=True,
        stdout=subprocess.DEVNULL,
    )
    return time.perf_counter() - started, cpu() - cpu_before


def fmpy_loop(seconds: float, rows_to: pathlib.Path | None = None, every: int = 2) -> float:
    """The hand loop of docs/interop.md; with `rows_to`, also the rows the harness writes to
    results.csv by default (every `every` steps: time, y_ref, y, u, e0, K_sp, K_sp_hat, mu),
    written as CSV at the end."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    started = time.perf_counter()

    def load(path, name):
        md = read_model_description(path)
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        fmu.instantiate()
        return fmu, {v.name: v.valueReference for v in md.modelVariables}

    ctrl, cv = load(str(FMU_DIR / "fatigue_controller.fmu"), "controller")
    plant, pv = load(str(FMU_DIR / "plant_hydraulic.fmu"), "plant")
    steps = int(round(seconds / STEP))
    for f in (ctrl, plant):
        f.setupExperiment(startTime=0.0, stopTime=steps * STEP)
        f.enterInitializationMode()
    y_mu, c_in, c_u, p_u = [pv["y"], pv["mu"]], [cv["y"], cv["mu"]], [cv["u"]], [pv["u"]]

    def propagate():
        ctrl.setReal(c_in, plant.getReal(y_mu))
        plant.setReal(p_u, ctrl.getReal(c_u))

    propagate()
    for f in (ctrl, plant):
        f.exitInitializationMode()
    rows = []
    c_row, p_row = [cv["y_ref"], cv["y"], cv["u"], cv["e0"], cv["K_sp_hat"], cv["mu"]], [pv["K_sp"]]
    for n in range(steps):
        propagate()
        if rows_to is not None and n % every == 0:
            y_ref, y, u, e0, k_hat, mu = ctrl.getReal(c_row)
            rows.append((n * STEP, y_ref, y, u, e0, plant.getReal(p_row)[0], k_hat, mu))
        ctrl.doStep(currentCommunicationPoint=n * STEP, communicationStepSize=STEP)
        plant.doStep(currentCommunicationPoint=n * STEP, communicationStepSize=STEP)
    for f in (ctrl, plant):
        f.terminate()
        f.freeInstance()
    if rows_to is not None:
        import csv

        with open(rows_to, "w", newline="") as out:
            writer = csv.writer(out)
            writer.writerow(["time", "y_ref", "y", "u", "e0", "K_sp", "K_sp_hat", "mu"])
            writer.writerows(rows)
    return time.perf_counter() - started


def fmpy_ssp(ssp: pathlib.Path, seconds: float) -> float:
    from fmpy.ssp.simulation import simulate_ssp

    started = time.perf_counter()
    simulate_ssp(str(ssp), stop_time=seconds, step_size=STEP)
    return time.perf_counter() - started


def libcosim(ssp: pathlib.Path, seconds: float) -> float:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.ERROR)
    started = time.perf_counter()
    execution = CosimExecution.from_ssp_file(str(ssp), step_size=int(round(STEP * 1e9)))
    execution.simulate_until(int(round(seconds * 1e9)))
    return time.perf_counter() - started


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=200.0, help="simulated time (s)")
    args = parser.parse_args()
    for path in [HARNESS, FMU_DIR / "fatigue_controller.fmu", FMU_DIR / "plant_hydraulic.fmu"]:
        if not path.exists():
            print(f"bench_masters: {path} is missing: run `cargo run --release -p harness -- package`",
                  file=sys.stderr)
            return 2
    steps = int(round(args.seconds / STEP))
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        ssp = tmp / "paper.ssp"
        subprocess.run([str(HARNESS), "export-ssp", "--stop-time", str(args.seconds), "--out", str(ssp)],
                       check=True, stdout=subprocess.DEVNULL)
        # Best of three for the harness (its run is short enough to be noisy).
        harness, harness_cpu = min(harness_run(tmp / f"h{k}", args.seconds) for k in range(3))
        sparse, sparse_cpu = min(harness_run(tmp / f"s{k}", args.seconds, "--output-interval", "1")
                                 for k in range(3))
        summary = json.loads((tmp / "h0" / "summary.json").read_text())
        assert summary["iso12108_pass"], summary
        results = [
            ("harness (results.csv every 2 ms: 100 000 rows)", harness),
            ("harness (results.csv every 1 s)", sparse),
            ("fmpy, hand loop over FMU2Slave", fmpy_loop(args.seconds)),
            ("fmpy, the same loop writing the rows every 2 ms",
             fmpy_loop(args.seconds, rows_to=tmp / "fmpy_rows.csv")),
            ("fmpy, simulate_ssp", fmpy_ssp(ssp, args.seconds)),
            ("libcosim (libcosimpy), simulate_until", libcosim(ssp, args.seconds)),
        ]
    print(f"paper scenario on the servo-hydraulic machine, {args.seconds:g} s = {steps} coupled steps")
    print(f"{'master':<50} {'wall':>9} {'per step':>12} {'/ harness':>10} {'/ harness 1 s':>14}")
    for name, wall in results:
        print(f"{name:<50} {wall:>7.2f} s {wall / steps * 1e6:>9.3f} µs {wall / harness:>9.1f}x"
              f" {wall / sparse:>13.1f}x")
    print(f"harness CPU time, all threads (the fastest run's): {harness_cpu:.3f} s every 2 ms, "
          f"{sparse_cpu:.3f} s every 1 s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
