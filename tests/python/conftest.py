"""Shared fixtures: the packaged FMUs and the Rust harness binary, built by scripts/test.sh."""

import pathlib
import tomllib
import xml.etree.ElementTree as ET

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU_DIR = ROOT / "target" / "fmu"
HARNESS = ROOT / "target" / "release" / "harness"
# The project's FMUs, from the one catalogue.
CATALOGUE = tomllib.loads((ROOT / "catalogue.toml").read_text())
FMUS = [CATALOGUE["controller"]["model_identifier"]] + [p["model_identifier"] for p in CATALOGUE["plant"]]
PLANTS = {p["name"]: p["model_identifier"] for p in CATALOGUE["plant"]}


def machine_type(identifier: str) -> int:
    """The plant's constant `machine_type` output, as its committed modelDescription declares
    it: the controller's `actuator` for that plant."""
    root = ET.parse(ROOT / "modelDescription" / f"{identifier}.xml").getroot()
    variable = root.find("ModelVariables/ScalarVariable[@name='machine_type']")
    return int(variable.find("Integer").get("start"))


ACTUATOR = {name: machine_type(identifier) for name, identifier in PLANTS.items()}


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
