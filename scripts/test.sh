#!/usr/bin/env bash
# Every test: format and lint checks, the Rust unit and integration tests (which load the
# packaged FMUs through the FMI API), and the Python checks with fmpy in .venv.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --python --wine

cargo fmt --all -- --check
cargo clippy --workspace --all-targets -q -- -D warnings
cargo build --release -q -p harness
cargo run --release -q -p harness -- package
cargo test --workspace -q
.venv/bin/python -m pytest -q tests/python
