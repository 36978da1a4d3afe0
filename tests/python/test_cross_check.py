"""The compatibility information in the FMI cross-check layout (scripts/cross_check.py):
fmpy's validate_vendor_repo finds no problem in it, and fmpy's result passes for every FMU."""

import subprocess
import sys

from conftest import CATALOGUE, FMU_DIR, ROOT


def test_the_vendor_layout_validates_and_fmpy_passes_every_fmu(tmp_path, harness_binary):
    made = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "cross_check.py"), "--out", str(tmp_path),
         "--harness", str(harness_binary), "--fmu-dir", str(FMU_DIR)],
        capture_output=True, text=True)
    assert made.returncode == 0, made.stderr
    checked = subprocess.run(
        [sys.executable, "-m", "fmpy.cross_check.validate_vendor_repo", str(tmp_path)],
        capture_output=True, text=True)
    assert checked.returncode == 0, checked.stdout
    assert "0 problems found" in checked.stdout
    models = [CATALOGUE["controller"]["model_identifier"]] + [p["model_identifier"] for p in CATALOGUE["plant"]]
    # Each model for linux64 and win64, and fmpy's four results.
    assert "Validated 8 FMUs and 4 results" in checked.stdout
    for model in models:
        passed = list(tmp_path.glob(f"results/2.0/cs/linux64/FMPy/*/fatigue-fmi/*/{model}/passed"))
        assert passed, f"fmpy's result for {model} did not pass"
        for platform in ("linux64", "win64"):
            folder = next(tmp_path.glob(f"fmus/2.0/cs/{platform}/fatigue-fmi/*/{model}"))
            for suffix in (".fmu", "_ref.csv", "_in.csv", "_ref.opt"):
                assert (folder / f"{model}{suffix}").is_file(), (folder, suffix)
            header = (folder / f"{model}_ref.csv").read_text().splitlines()[0].split(",")
            assert header[0] == '"time"' and len(header) <= 11
