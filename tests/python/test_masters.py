"""The controller + hydraulic plant system in masters we did not write, from the SSP archive
that `harness export-ssp` writes: fmpy's SSP simulation and libcosim. Both are Jacobi masters
(every FMU steps with the inputs of the previous communication point), so they are compared
with the Rust master run with --jacobi; the Gauss-Seidel run, which the harness uses by
default, differs by the one-step delay Jacobi adds on the feedthrough path y -> u."""

import csv
import subprocess

import numpy as np
import pytest

from conftest import ROOT

STEP = 1e-3
SECONDS = 30.0


def rust_run(harness_binary, out, *extra):
    subprocess.run(
        [str(harness_binary), "run", "--quiet", "--no-figure", "--stop-time", str(SECONDS),
         "--output-interval", str(STEP), "--out", str(out), *extra],
        check=True,
        stdout=subprocess.DEVNULL,
    )
    with open(out / "results.csv") as f:
        reader = csv.reader(f)
        header = next(reader)
        data = np.array([[float(x) for x in row] for row in reader])
    return data[:, 0], data[:, header.index("y")]


@pytest.fixture(scope="module")
def ssp(tmp_path_factory, harness_binary):
    path = tmp_path_factory.mktemp("ssp") / "paper.ssp"
    subprocess.run([str(harness_binary), "export-ssp", "--stop-time", str(SECONDS), "--out", str(path)],
                   check=True, stdout=subprocess.DEVNULL)
    return path


@pytest.fixture(scope="module")
def jacobi(tmp_path_factory, harness_binary):
    return rust_run(harness_binary, tmp_path_factory.mktemp("jacobi"), "--jacobi")


def test_the_archive_is_valid_ssp(ssp):
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(ssp), validate=True)  # against the SSP 1.0 schema
    names = sorted(c.name for c in ssd.system.elements)
    assert names == ["controller", "plant"]
    connections = sorted((c.startElement, c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections)
    assert connections == [
        ("controller", "u", "plant", "u"),
        ("plant", "machine_type", "controller", "machine_type"),
        ("plant", "mu", "controller", "mu"),
        ("plant", "p_vessel", "controller", "p_vessel"),
        ("plant", "y", "controller", "y"),
        ("plant", "z", "controller", "z"),
    ]


def without_protection(parameter_set=None):
    """`parameter_set` (a new one if None) with the controller's protection off.

    fmpy's SSP master starts every connector at 0, so the controller's first sample is
    y = mu = 0 while the specimen holds 5 kN: the estimate's filters start on that, and the
    start transient swings the force to 10 kN and -1.8 kN within 0.3 s. The protection, on
    by default, rightly stops a test that puts a C(T) specimen into compression (docs/cli.md);
    these tests compare how the masters couple the FMUs, so they run with it off."""
    from fmpy.ssp.ssd import Parameter, ParameterSet

    if parameter_set is None:
        parameter_set = ParameterSet(parameters=[])
    parameter_set.parameters += [
        Parameter(name="controller.force_limit_fraction", type="Real", value="0"),
        Parameter(name="controller.saturation_trip_s", type="Real", value="0"),
    ]
    return parameter_set


def test_fmpy_ssp_simulation_agrees_with_the_rust_jacobi_master(ssp, jacobi):
    from fmpy.ssp.simulation import simulate_ssp

    # The Rust run's protection never trips (its master exchanges the initial outputs), so
    # it runs the same with it on or off.
    result = simulate_ssp(str(ssp), stop_time=SECONDS, step_size=STEP, parameter_set=without_protection())
    y = result["plant.y"]
    t_rust, y_rust = jacobi
    # fmpy's row k holds the outputs after step k, the Rust row k + 1 the same instant.
    n = min(len(y), len(y_rust) - 1)
    dy = np.abs(y[:n] - y_rust[1 : n + 1])
    settled = int(5.0 / STEP)
    print(f"fmpy SSP vs Rust Jacobi: max |dy| first 5 s {dy[:settled].max():.1f} N, after {dy[settled:].max():.2e} N")
    # fmpy's SSP master starts every connector at 0 instead of exchanging the initial outputs,
    # so the controller's first step sees y = 0: a start transient that dies out within 5 s.
    assert dy[settled:].max() < 1e-6


def test_libcosim_agrees_with_the_rust_jacobi_master(ssp, jacobi):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    # libcosim keeps time in integer nanoseconds.
    execution = CosimExecution.from_ssp_file(str(ssp), step_size=int(round(STEP * 1e9)))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    index = {s.name.decode(): s.index for s in execution.slave_infos()}
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(index["plant"])}
    steps = int(round(SECONDS / STEP))
    y = np.empty(steps)
    for k in range(steps):
        execution.step(1)
        y[k] = observer.last_real_values(index["plant"], [refs["y"]])[0]
    t_rust, y_rust = jacobi
    dy = np.abs(y - y_rust[1 : steps + 1])
    print(f"libcosim vs Rust Jacobi: max |dy| = {dy.max():.2e} N over {steps} steps")
    # libcosim exchanges the initial outputs in initialization mode, as the harness does.
    assert dy.max() < 1e-6


def worst_cycle_error_pct(result, first_cycle, last_cycle):
    """The largest peak or range error, in % of the paper's desired 8 kN peak and 6 kN range,
    of the 1 Hz cycles [first_cycle, last_cycle) of an fmpy result."""
    t, y = result["time"], result["plant.y"]
    worst = 0.0
    for k in range(first_cycle, last_cycle):
        cycle = y[(t >= k) & (t < k + 1)]
        peak, valley = cycle.max(), cycle.min()
        worst = max(worst, abs(peak - 8000.0) / 80.0, abs(peak - valley - 6000.0) / 60.0)
    return worst


@pytest.mark.parametrize("plant", ["hydraulic", "dc-motor", "linear-motor"])
def test_fmpy_simulate_ssp_with_the_archives_parameter_set_runs_every_machine(tmp_path, harness_binary, plant):
    """fmpy's simulate_ssp applies no SSD parameter bindings, only a parameter set its caller
    passes: the archive carries one (resources/parameters.ssv), and with it every machine,
    the DC motor included (whose controller must be told actuator = 2), keeps every cycle
    after the first 5 s within ISO 12108's 2 %."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssv

    ssp = tmp_path / f"{plant}.ssp"
    subprocess.run([str(harness_binary), "export-ssp", "--plant", plant, "--stop-time", "20", "--out", str(ssp)],
                   check=True, stdout=subprocess.DEVNULL)
    parameters = without_protection(read_ssv(str(ssp), resource="resources/parameters.ssv"))
    result = simulate_ssp(str(ssp), stop_time=20.0, step_size=STEP, parameter_set=parameters)
    worst = worst_cycle_error_pct(result, 5, 19)
    print(f"{plant}: fmpy simulate_ssp with the parameter set, worst cycle 5-19: {worst:.3f} %")
    assert worst < 2.0


def test_a_dc_motor_system_without_its_parameter_set_is_refused_at_its_first_steps(tmp_path, harness_binary, capfd):
    """Without the parameter set the controller keeps its default actuator = 1 (hydraulic);
    the plant's constant machine_type output (2, connected in the SSD) tells it otherwise, and
    the controller refuses to step, with a logged message, instead of computing an estimate of
    the wrong machine (a 507 % range error before this check)."""
    from fmpy.fmi1 import FMICallException
    from fmpy.ssp.simulation import simulate_ssp

    ssp = tmp_path / "dc-motor.ssp"
    subprocess.run([str(harness_binary), "export-ssp", "--plant", "dc-motor", "--stop-time", "20", "--out", str(ssp)],
                   check=True, stdout=subprocess.DEVNULL)
    with pytest.raises(FMICallException):
        simulate_ssp(str(ssp), stop_time=20.0, step_size=STEP)
    out, err = capfd.readouterr()
    refusal = [line for line in (out + err).splitlines() if "machine_type" in line]
    print(refusal)
    assert refusal, out + err
    assert "set actuator = 2" in refusal[0]
    # Refused at the first step that sees the plant's declaration: fmpy's Jacobi master
    # starts the connectors at 0, so that is the second.
    assert f"at t = {STEP} s" in refusal[0]
