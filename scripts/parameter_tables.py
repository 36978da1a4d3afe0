#!/usr/bin/env python3
"""Rewrite the parameter tables of docs/parameters.md (between the params markers) from the committed
modelDescription files, so the documentation follows the code's variable tables."""

import pathlib
import re
import tomllib
import xml.etree.ElementTree as ET

ROOT = pathlib.Path(__file__).resolve().parents[1]
CATALOGUE = tomllib.loads((ROOT / "catalogue.toml").read_text())
FMUS = [(f["model_identifier"], f["title"]) for f in [CATALOGUE["controller"], *CATALOGUE["plant"]]]


def table(identifier: str, title: str) -> str:
    root = ET.parse(ROOT / "modelDescription" / f"{identifier}.xml").getroot()
    lines = [f"#### {title} `{identifier}`", "", "| name | causality | unit | default | range | description |", "|---|---|---|---|---|---|"]
    for v in root.find("ModelVariables"):
        t = list(v)[0]
        lo, hi = t.get("min"), t.get("max")
        rng = f"[{lo if lo is not None else '-inf'}, {hi if hi is not None else 'inf'}]" if lo is not None or hi is not None else ""
        start = t.get("start", "")
        if t.tag == "String":
            start = f'"{start}"'
        desc = v.get("description", "").replace("|", "\\|")
        lines.append(f"| `{v.get('name')}` | {v.get('causality')} | {t.get('unit', '')} | {start} | {rng} | {desc} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    readme = ROOT / "docs" / "parameters.md"
    text = readme.read_text()
    body = "\n".join(table(i, t) for i, t in FMUS)
    new = re.sub(r"(<!-- params:begin -->\n).*?(<!-- params:end -->)", lambda m: m.group(1) + body + m.group(2), text, flags=re.S)
    readme.write_text(new)


if __name__ == "__main__":
    main()
