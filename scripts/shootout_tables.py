#!/usr/bin/env python3
"""Rewrite the tables of docs/shootout.md (between the shootout markers) from the shoot-out
sweeps' points.csv files:

    scripts/shootout_tables.py out/sweep-shootout/points.csv out/sweep-shootout-frames/points.csv
"""

import csv
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "shootout.md"
CONTROLLERS = ["fixed gain", "PVC", "APC", "estimator", "estimator + PVC"]
# The cycle in which the 30 % step falls (scenarios/tables/stiffness-step-30pct.csv).
STEP_CYCLE = 15


def load(path: pathlib.Path) -> dict:
    """Rows by (machine or frame, specimen, noise, controller, f); noise 0 where not an axis."""
    rows = {}
    with path.open(newline="") as f:
        for r in csv.DictReader(f):
            machine = r.get("run.machine") or r["frame"]
            noise = float(r.get("plant.noise_y") or 0.0)
            key = (machine, r["specimen"], noise, r["controller"], float(r["controller.f"]))
            rows[key] = r
    return rows


def error_cell(r: dict) -> str:
    if r["status"] != "completed" or not r["max_range_error_pct"]:
        return f"{r['status']}"
    e = float(r["max_range_error_pct"])
    text = f"{e:.2f}" if e < 100 else f"{e:.0f}"
    return text if r["iso12108_pass"] == "true" else f"**{text}** ✗"


def values(rows: dict, field: str) -> list:
    return sorted({k[field] for k in rows}, key=lambda v: (isinstance(v, str), v))


def errors_table(rows: dict, noise: float) -> str:
    machines = list(dict.fromkeys(k[0] for k in rows))
    specimens = list(dict.fromkeys(k[1] for k in rows))
    freqs = sorted({k[4] for k in rows})
    lines = [
        "| machine | specimen | f [Hz] | " + " | ".join(CONTROLLERS) + " |",
        "|---|---|---|" + "---|" * len(CONTROLLERS),
    ]
    for m in machines:
        for s in specimens:
            for f in freqs:
                cells = [error_cell(rows[(m, s, noise, c, f)]) for c in CONTROLLERS]
                lines.append(f"| {m} | {s} | {f:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def step_table(rows: dict) -> str:
    """Cycles outside the band, and the cycles after the step until every later one passes."""
    machines = list(dict.fromkeys(k[0] for k in rows))
    step = next(s for s in dict.fromkeys(k[1] for k in rows) if "step" in s)
    freqs = sorted({k[4] for k in rows})
    lines = [
        "| machine | f [Hz] | " + " | ".join(CONTROLLERS) + " |",
        "|---|---|" + "---|" * len(CONTROLLERS),
    ]
    for m in machines:
        for f in freqs:
            cells = []
            for c in CONTROLLERS:
                r = rows[(m, step, 0.0, c, f)]
                failed = int(r["cycles_failed"])
                last = r["last_failed_cycle"]
                if failed == 0:
                    cells.append("0")
                    continue
                recovered = int(last) - STEP_CYCLE + 1 if last and int(last) >= STEP_CYCLE else 0
                cells.append(f"{failed} ({recovered})")
            lines.append(f"| {m} | {f:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def effort_table(rows: dict) -> str:
    """RMS and peak u on the paper's fall, with noise."""
    machines = list(dict.fromkeys(k[0] for k in rows))
    fall = next(s for s in dict.fromkeys(k[1] for k in rows) if "200" in s)
    freqs = sorted({k[4] for k in rows})
    lines = [
        "| machine | f [Hz] | " + " | ".join(CONTROLLERS) + " |",
        "|---|---|" + "---|" * len(CONTROLLERS),
    ]
    for m in machines:
        for f in freqs:
            cells = []
            for c in CONTROLLERS:
                r = rows[(m, fall, 5.0, c, f)]
                cells.append(f"{float(r['u_rms_V']):.3f} / {float(r['u_peak_V']):.2f}")
            lines.append(f"| {m} | {f:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def first_passing_table(rows: dict) -> str:
    """The first cycle inside the band on the constant specimen (the first evaluated is 3)."""
    machines = list(dict.fromkeys(k[0] for k in rows))
    constant = next(s for s in dict.fromkeys(k[1] for k in rows) if s == "constant")
    freqs = sorted({k[4] for k in rows})
    lines = [
        "| machine | f [Hz] | " + " | ".join(CONTROLLERS) + " |",
        "|---|---|" + "---|" * len(CONTROLLERS),
    ]
    for m in machines:
        for f in freqs:
            cells = []
            for c in CONTROLLERS:
                r = rows[(m, constant, 0.0, c, f)]
                first = r["first_passed_cycle"] or "none"
                last = r["last_failed_cycle"]
                stays = "" if not last or (first != "none" and int(last) < int(first)) else f", last out {last}"
                cells.append(f"{first}{stays}")
            lines.append(f"| {m} | {f:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> None:
    if len(sys.argv) != 3:
        sys.exit(__doc__.strip())
    rows = load(pathlib.Path(sys.argv[1]))
    frames = load(pathlib.Path(sys.argv[2]))
    tables = {
        "errors-noise-0": errors_table(rows, 0.0),
        "errors-noise-5": errors_table(rows, 5.0),
        "step": step_table(rows),
        "first-passing": first_passing_table(rows),
        "effort": effort_table(rows),
        "frames": errors_table(frames, 0.0).replace("| machine |", "| frame |", 1),
    }
    text = DOC.read_text()
    for name, table in tables.items():
        pattern = re.compile(rf"(<!-- shootout:{name} -->\n)(?:.*?\n)?(<!-- /shootout:{name} -->)", re.S)
        if not pattern.search(text):
            sys.exit(f"{DOC}: no <!-- shootout:{name} --> ... <!-- /shootout:{name} --> markers")
        text = pattern.sub(lambda m: m.group(1) + table + "\n" + m.group(2), text)
    DOC.write_text(text)
    print(f"{DOC}: {len(tables)} tables from {len(rows)} + {len(frames)} points")


if __name__ == "__main__":
    main()
