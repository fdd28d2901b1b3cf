#!/usr/bin/env bash
# One against two OpenMP threads, on an idle machine and beside a competing busy process (issue
# 25: "2 threads never worse than 1.2x the one-thread time"), for each OpenMP wait policy given:
# `grainhodge bench` on the same packing, the configurations in rotating order, ROUNDS rounds;
# prints every run and, per configuration, the median throughput and the two-thread time over
# the one-thread time of the same wait policy and load.
#
#   bench/threads_busy.sh [BINARY=build/apps/grainhodge/grainhodge] [ROUNDS=5] [STEPS=500] [PACKING=tests/data/packing_10k.csv]
# Environment: POLICIES (default "active passive": OMP_WAIT_POLICY values; "default" leaves it
# unset), LOADS (default "idle busy"; busy = one shell busy loop for the run's duration).
# Run it on an otherwise idle machine: any other job is a competing process the "idle" rows miss.
set -euo pipefail
bin=${1:-build/apps/grainhodge/grainhodge} rounds=${2:-5} steps=${3:-500}
packing=${4:-$(dirname "$0")/../tests/data/packing_10k.csv}
read -r -a policies <<< "${POLICIES:-active passive}"
read -r -a loads <<< "${LOADS:-idle busy}"
out=$(mktemp)
rate() {  # threads policy
  if [ "$2" = default ]; then env -u OMP_WAIT_POLICY "$bin" --threads "$1" bench --packing "$packing" --steps "$steps"
  else OMP_WAIT_POLICY=$2 "$bin" --threads "$1" bench --packing "$packing" --steps "$steps"; fi | sed -n 's/^particle-steps\/s: //p'
}
for load in "${loads[@]}"; do
  busy=
  if [ "$load" = busy ]; then (while :; do :; done) & busy=$!; fi
  for ((k = 1; k <= rounds; k++)); do
    for p in "${policies[@]}"; do
      for t in 1 2; do echo "$load $p $t $(rate "$t" "$p")" | tee -a "$out"; done
    done
  done
  [ -n "$busy" ] && kill "$busy"
done
python3 - "$out" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
med = {}
for load, p, t, r in rows:
    med.setdefault((load, p, t), []).append(float(r))
print("| load | OMP_WAIT_POLICY | 1 thread [particle-steps/s] | 2 threads | time 2 threads / 1 thread |")
print("|---|---|---|---|---|")
for (load, p, t) in sorted(med):
    if t != "1":
        continue
    one, two = statistics.median(med[(load, p, "1")]), statistics.median(med[(load, p, "2")])
    print(f"| {load} | {p} | {one:.3g} | {two:.3g} | {one / two:.2f} |")
PY
