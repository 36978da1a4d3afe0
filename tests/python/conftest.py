"""Shared fixtures: the packaged FMUs and the Rust harness binary, built by scripts/test.sh."""

import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU_DIR = ROOT / "target" / "fmu"
HARNESS = ROOT / "target" / "release" / "harness"
FMUS = ["fatigue_controller", "plant_hydraulic", "plant_dc_motor", "plant_linear_motor"]
PLANTS = {"hydraulic": "plant_hydraulic", "dc-motor": "plant_dc_motor", "linear-motor": "plant_linear_motor"}


def fmu_path(identifier: str) -> pathlib.Path:
    path = FMU_DIR / f"{identifier}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} is missing: run `cargo run --release -p harness -- package` first")
    return path


@pytest.fixture(scope="session")
def harness_binary() -> pathlib.Path:
    if not HARNESS.is_file():
        pytest.fail(f"{HARNESS} is missing: run `cargo build --release -p harness` first")
    return HARNESS
