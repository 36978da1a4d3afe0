#!/usr/bin/env bash
# Instructions per coupled step of the harness and of the thinnest master on the same FMUs,
# counted by valgrind's callgrind: the same figure on every run, where the wall times of
# `cargo bench --bench masters` on a shared VM move by up to a factor of two from run to run.
# Each figure is the difference between a 40 s and a 20 s run of the paper scenario (so the
# start-up, the same in both, drops out), over the 20 000 steps between; "loop" counts the
# thread that steps the FMUs, "all" adds the CSV writer threads (an upper bound: they look
# for blocks on a timer, which under valgrind's slowdown fires many times as often per step
# as natively). The ratios are of the loop thread's. Then the reference loop per machine at a
# constant, a ramped and a growing K_sp. Takes about two minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v valgrind >/dev/null; then
  if [ "$(id -u)" -eq 0 ]; then SUDO=""; else SUDO="sudo"; fi
  $SUDO apt-get update -qq && $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq valgrind >/dev/null
fi
cargo run --release -q -p harness -- package >/dev/null
cargo bench -q --bench masters --no-run 2>&1 | grep -v '^ *Finished' || true
bench=$(cargo bench -q --bench masters --no-run --message-format=json 2>/dev/null \
  | python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("executable") and m["target"]["name"] == "masters":
        print(m["executable"])')
if [ -z "$bench" ]; then
  echo "bench_instructions: the masters bench did not build" >&2
  exit 1
fi
python3 - "$bench" <<'PY'
import glob, os, subprocess, sys, tempfile

bench = sys.argv[1]
SHORT, LONG = 20, 40
steps = (LONG - SHORT) * 1000


def counts(case, variant, seconds, tmp):
    """Instructions of the stepping thread and of all threads, for one run."""
    stem = os.path.join(tmp, f"{case}-{variant}-{seconds}")
    subprocess.run(
        ["valgrind", "--tool=callgrind", "--separate-threads=yes", f"--callgrind-out-file={stem}",
         bench, "one", case, variant, str(seconds)],
        check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    totals = {}
    for path in glob.glob(stem + "-*"):
        with open(path) as f:
            for line in f:
                if line.startswith("totals:"):
                    totals[path.rsplit("-", 1)[1]] = int(line.split()[1])
    return totals["01"], sum(totals.values())


# A first run after the FMUs changed unpacks them into the user's cache: do that once for
# every FMU here, outside the counts.
for plant in ["hydraulic", "dc-motor", "linear-motor"]:
    subprocess.run([bench, "one", f"{plant}:0", "reference", "0.01"], check=True,
                   stdout=subprocess.DEVNULL)

variants = ["harness", "harness-1s", "reference", "reads", "merged", "file"]
print(f"instructions per coupled step (callgrind, {LONG} s minus {SHORT} s of the scenario), loop thread / all threads")
print(f"{'case':<10}" + "".join(f"{v:>16}" for v in variants)
      + f"{'h/ref':>8}{'h1s/ref':>9}{'h/reads':>9}{'h/merged':>10}{'h/file':>8}")
with tempfile.TemporaryDirectory() as tmp:
    for case in ["paper", "constant"]:
        per_step = {}
        for v in variants:
            short, long = counts(case, v, SHORT, tmp), counts(case, v, LONG, tmp)
            per_step[v] = tuple((b - a) / steps for a, b in zip(short, long))
        loop = {v: per_step[v][0] for v in variants}
        cells = "".join(f"{per_step[v][0]:>9.0f} / {per_step[v][1]:<4.0f}" for v in variants)
        print(f"{case:<10}{cells}"
              f"{loop['harness'] / loop['reference']:>7.2f}x{loop['harness-1s'] / loop['reference']:>8.2f}x"
              f"{loop['harness'] / loop['reads']:>8.2f}x{loop['harness'] / loop['merged']:>9.2f}x"
              f"{loop['harness'] / loop['file']:>7.2f}x")
    # A changing stiffness against a constant one, per machine, through the FMUs (the
    # reference loop, the 130k test's parameters): K_sp_profile 0, 1 (the paper's ramp), 3
    # (Paris-law growth).
    print()
    print("the reference loop on the 130k test's parameters, instructions per coupled step")
    print(f"{'plant':<14}{'constant K_sp':>15}{'ramp':>8}{'growth':>8}{'ramp/const':>12}{'growth/const':>14}")
    for plant in ["hydraulic", "dc-motor", "linear-motor"]:
        per_step = []
        for profile in [0, 1, 3]:
            case = f"{plant}:{profile}"
            short, long = counts(case, "reference", SHORT, tmp), counts(case, "reference", LONG, tmp)
            per_step.append((long[0] - short[0]) / steps)
        constant, ramp, growth = per_step
        print(f"{plant:<14}{constant:>15.0f}{ramp:>8.0f}{growth:>8.0f}{ramp / constant:>11.2f}x{growth / constant:>13.2f}x")
PY
