#!/usr/bin/env bash
# Every benchmark, in one run on this machine (figures in docs/benchmarks.md):
# the harness against the thinnest master and the controller-period latency, the same in
# instructions per step (valgrind), one model step in-process, the masters a user would
# otherwise pick (fmpy, libcosim), and the full 130 000-cycle test end to end with its peak
# memory, beside the thinnest master over as many steps of it. Takes two and a half to four
# minutes once built (2 min 22 s on 2026-12-17), as the shared host runs.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --python
if [ ! -x /usr/bin/time ]; then
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq time >/dev/null
fi
cargo build --release -q -p harness
cargo run --release -q -p harness -- package >/dev/null

echo "== harness vs the thinnest master (cargo bench --bench masters)"
cargo bench -q --bench masters
echo
echo "== the same, in instructions (scripts/bench_instructions.sh)"
scripts/bench_instructions.sh
echo
echo "== one model step in-process (cargo bench --bench model_steps)"
cargo bench -q --bench model_steps
echo
echo "== other masters on the same FMUs (scripts/bench_masters.py)"
.venv/bin/python scripts/bench_masters.py
echo
echo "== scenarios/carbon-steel-130k.toml end to end"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# The test ends when the specimen fails: an interlock stop, exit status 3.
status=0
/usr/bin/time -f "wall %e s, peak RSS %M KB" \
  target/release/harness run --scenario scenarios/carbon-steel-130k.toml --out "$out/run" --quiet --no-figure \
  || status=$?
if [ "$status" -ne 0 ] && [ "$status" -ne 3 ]; then
  echo "bench: the 130k run failed (exit $status)" >&2
  exit "$status"
fi
harness_us=$(python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(f\"{s['wall_s'] / s['steps'] * 1e6:.4f}\")" "$out/run/summary.json")
python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(f\"{s['steps']} steps, {s['wall_s'] / s['steps'] * 1e6:.3f} µs per coupled step\")" "$out/run/summary.json"
# The floor under that figure: the thinnest master (set/get/doStep, no observers) over as
# many steps of the same test on the same FMUs, right after it.
floor=$(cargo bench -q --bench masters -- one hydraulic:3 reference 129700)
echo "the thinnest master over the same test: $floor"
python3 -c "import re,sys; r=float(re.search(r'([0-9.]+) µs', sys.argv[2]).group(1)); print(f'harness / thinnest master: {float(sys.argv[1]) / r:.2f}x; the thinnest master takes {r * 129.7:.1f} s for the 129.7e6 steps')" "$harness_us" "$floor"
echo
echo "== harness sweep: 40 points with --jobs 1 and --jobs 2 (benches/sweep-40.toml)"
one=$(target/release/harness sweep --plan benches/sweep-40.toml --out "$out/sweep1" --jobs 1 --quiet)
two=$(target/release/harness sweep --plan benches/sweep-40.toml --out "$out/sweep2" --jobs 2 --quiet)
echo "--jobs 1: $(echo "$one" | head -2 | tr '\n' ' ')"
echo "--jobs 2: $(echo "$two" | head -2 | tr '\n' ' ')"
python3 - "$one" "$two" <<'PY'
import re, sys
wall = [float(re.search(r"in ([0-9.]+) s", t).group(1)) for t in sys.argv[1:]]
start = [float(re.search(r"start-up ([0-9.]+) ms", t).group(1)) for t in sys.argv[1:]]
print(f"speedup --jobs 2 over --jobs 1: {wall[0] / wall[1]:.2f}x; per-point start-up {start[0]:.2f} ms (1 job), {start[1]:.2f} ms (2 jobs)")
PY
