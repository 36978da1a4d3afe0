#!/usr/bin/env bash
# The main job on a fresh clone: install what is missing, build and package the FMUs, run the
# paper's Fig. 3 scenario with and without the estimator on each machine (the servo-hydraulic
# one is the paper's), print the verdicts and where the files are.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
if [ ! -x target/release/harness ]; then
  echo "main: first build of the harness and the four FMUs for Linux and Windows (about 5 minutes on a new machine)"
fi
cargo build --release -p harness
cargo run --release -q -p harness -- package
plants=$(python3 -c 'import tomllib; print(" ".join(p["name"] for p in tomllib.load(open("catalogue.toml", "rb"))["plant"]))')
for plant in $plants; do
  echo
  echo "== $plant machine"
  cargo run --release -q -p harness -- paper --plant "$plant" --out "out/paper-$plant" "$@"
done
echo
echo "files: out/paper-{${plants// /,}}/{with-estimator,without-estimator}/{results.csv,cycles.csv,waveforms.csv,units.json,summary.json,figure.png,figure.svg}"
