"""The FMUs in fmpy, a tool we did not write: validation, simulation of each FMU alone, and a
closed loop stepped by fmpy that must reproduce the Rust master's trajectory."""

import csv
import subprocess

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from conftest import ACTUATOR, FMUS, PLANTS, fmu_path


@pytest.mark.parametrize("identifier", FMUS)
def test_fmpy_validate_finds_no_problems(identifier):
    problems = validate_fmu(str(fmu_path(identifier)))
    assert problems == [], "\n".join(problems)


@pytest.mark.parametrize("identifier", FMUS)
def test_each_fmu_simulates_alone_with_its_default_experiment(identifier):
    md = read_model_description(str(fmu_path(identifier)))
    # The DefaultExperiment's step (fmpy takes it as the output interval, and steps at the
    # output interval), over the whole default stop time.
    step = float(md.defaultExperiment.stepSize)
    result = simulate_fmu(str(fmu_path(identifier)), output_interval=step)
    assert result["time"][-1] == pytest.approx(float(md.defaultExperiment.stopTime))
    for name in result.dtype.names:
        assert np.all(np.isfinite(result[name].astype(float))), name


def test_the_controller_refuses_the_step_fmpy_picks_by_itself_and_says_why():
    """Without an output interval fmpy doubles the DefaultExperiment's 1 ms until the 200 s
    run has at most 1000 points: 0.256 s, beyond the law's h_max of 0.02 s. The controller
    refuses the first such fmi2DoStep with the reason, rather than printing numbers."""
    from fmpy.fmi1 import FMICallException

    messages = []
    with pytest.raises(FMICallException):
        simulate_fmu(str(fmu_path("fatigue_controller")),
                     logger=lambda *args: messages.append(args[-1].decode() if isinstance(args[-1], bytes) else str(args[-1])))
    assert any("h <= 0.02 s" in m and "not taken" in m for m in messages), messages


def test_the_hydraulic_plant_alone_holds_its_force_through_the_oil_column():
    # Zero command, closed valve: the trapped oil (stiffness 4 beta A^2 / V_t) and the
    # specimen are springs in series, so as K_sp falls the force follows quasi-statically
    # y = K (y0 + k_oil z0) / (K + k_oil), z0 = y0 / K0.
    result = simulate_fmu(str(fmu_path("plant_hydraulic")), stop_time=2.0, output_interval=1e-3)
    assert len(result) == 2001
    k_oil = 4 * 1.4e9 * 1.2e-3**2 / 2e-5
    y0, k0, k = result["y"][0], result["K_sp"][0], result["K_sp"][-1]
    expected = k * (y0 + k_oil * y0 / k0) / (k + k_oil)
    assert abs(result["y"][-1] - expected) < 0.5, (result["y"][-1], expected)
    assert expected < y0 - 5.0  # the check sees a real change


@pytest.mark.parametrize("plant_kind", sorted(PLANTS))
def test_a_plants_injected_fault_is_one_wrong_reading_and_flagged(plant_kind):
    """fault_time = 1 s on a 1 ms grid: the plant's y reads fault_value at exactly the one
    communication point t = 1 s, y_faulted says so there and nowhere else; the readings
    around it are the plant's own (they continue smoothly)."""
    start = {"fault_time": 1.0, "fault_mode": 0, "fault_value": -1e6}
    result = simulate_fmu(str(fmu_path(PLANTS[plant_kind])), stop_time=2.0, step_size=1e-3,
                          output_interval=1e-3, start_values=start, output=["y", "y_faulted"])
    faulted = np.flatnonzero(result["y_faulted"])
    assert list(result["time"][faulted]) == pytest.approx([1.0])
    assert result["y"][faulted[0]] == -1e6
    before, after = result["y"][faulted[0] - 1], result["y"][faulted[0] + 1]
    assert abs(after - before) < 100.0, (before, after)


class Instance:
    """One FMU2Slave with value references looked up by name."""

    def __init__(self, identifier, name, tmp_path):
        path = fmu_path(identifier)
        self.md = read_model_description(str(path))
        unzipped = extract(str(path), unzipdir=str(tmp_path / name))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=unzipped,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate()

    def get(self, *names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def set(self, names, values):
        self.fmu.setReal([self.vr[n] for n in names], list(values))


@pytest.mark.parametrize("plant_kind", sorted(PLANTS))
def test_fmpy_loop_matches_the_rust_master(tmp_path, harness_binary, plant_kind):
    """Gauss-Seidel in the order of the declared dependencies: plant outputs (no feedthrough)
    -> controller inputs, controller u (feedthrough of y, mu) -> plant, then both step."""
    h = 1e-3
    steps = 200_000
    out = tmp_path / "rust"
    subprocess.run(
        [str(harness_binary), "run", "--quiet", "--no-figure", "--plant", plant_kind, "--output-interval", str(h), "--out", str(out)],
        check=True,
    )
    with open(out / "results.csv") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = np.array([[float(x) for x in r] for r in reader])
    rust_y = rows[:, header.index("y")]
    rust_u = rows[:, header.index("u")]
    assert len(rust_y) == steps + 1

    controller = Instance(FMUS[0], "controller", tmp_path)
    plant = Instance(PLANTS[plant_kind], "plant", tmp_path)
    for inst in (controller, plant):
        inst.fmu.setupExperiment(startTime=0.0, stopTime=steps * h)
    # As the harness does: the controller's actuator follows the plant (Eq. 15-17).
    controller.fmu.setInteger([controller.vr["actuator"]], [ACTUATOR[plant_kind]])
    for inst in (controller, plant):
        inst.fmu.enterInitializationMode()

    def propagate():
        y, mu = plant.get("y", "mu")
        controller.set(["y", "mu"], [y, mu])
        (u,) = controller.get("u")
        plant.set(["u"], [u])
        return y, u

    propagate()
    for inst in (controller, plant):
        inst.fmu.exitInitializationMode()

    y_py = np.empty(steps + 1)
    u_py = np.empty(steps + 1)
    for n in range(steps + 1):
        t = n * h
        y_py[n], u_py[n] = propagate()
        if n < steps:
            controller.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    for inst in (controller, plant):
        inst.fmu.terminate()
        inst.fmu.freeInstance()

    dy = np.max(np.abs(y_py - rust_y))
    du = np.max(np.abs(u_py - rust_u))
    print(f"{plant_kind}: max |delta y| = {dy:.3e} N, max |delta u| = {du:.3e} V over {steps} steps")
    assert dy < 1e-6
    assert du < 1e-9 * max(1.0, np.max(np.abs(rust_u)))
