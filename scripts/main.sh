#!/usr/bin/env bash
# The main job on a fresh clone: install what is missing, build and package the FMUs, run the
# paper's Fig. 3 scenario with and without the estimator, print both verdicts and the files.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo run --release -q -p harness -- package
cargo run --release -q -p harness -- paper --out out/paper-hydraulic "$@"
echo
echo "files: out/paper-hydraulic/{with-estimator,without-estimator}/{results.csv,cycles.csv,summary.json,figure.png}"
