#!/usr/bin/env bash
# The long fuzz run: 1 000 000 random FMI calls per FMU (FUZZ_CALLS to change), then a shorter
# run under valgrind's memcheck (invalid reads/writes, use of uninitialized memory inside the
# FMU libraries) when valgrind is installed. Needs the packaged FMUs (scripts/main.sh or
# `cargo run --release -p harness -- package`).
set -euo pipefail
cd "$(dirname "$0")/.."
FUZZ_CALLS="${FUZZ_CALLS:-1000000}" cargo test --release -q --test fmi_fuzz -- --nocapture
if command -v valgrind >/dev/null 2>&1; then
  binary=$(cargo test --release -q --test fmi_fuzz --no-run --message-format=json 2>/dev/null \
    | python3 -c 'import json,sys; print([j["executable"] for j in map(json.loads, sys.stdin) if j.get("executable") and "fmi_fuzz" in j["executable"]][-1])')
  FUZZ_CALLS="${VALGRIND_CALLS:-20000}" valgrind --error-exitcode=3 -q "$binary" --test-threads=1 --nocapture
fi
