#!/usr/bin/env bash
# Side-by-side timing of `grainhodge run` (docs/performance.md, "The paper's run in 19 minutes"):
# the same scenario run by each configuration in turn, REPEATS rounds, then the median wall time
# of each (the run's own summary.json wall_seconds). Interleaving puts every configuration under
# the same machine load.
#
#   bench/run_ab.sh SCENARIO.toml REPEATS "BINARY THREADS" ["BINARY THREADS" ...]
#   e.g. bench/run_ab.sh first_0.3pct.toml 3 "old/grainhodge 1" "build/apps/grainhodge/grainhodge 1" \
#                                            "build/apps/grainhodge/grainhodge 2"
# Environment: OUT (scratch folder, default /tmp/gh_run_ab).
set -euo pipefail
[ $# -ge 3 ] || { sed -n '2,10p' "$0"; exit 2; }
scenario=$1 repeats=$2
shift 2
out=${OUT:-/tmp/gh_run_ab}
mkdir -p "$out"
: > "$out/times.txt"
for ((rep = 1; rep <= repeats; rep++)); do
  for cfg in "$@"; do
    read -r bin threads <<< "$cfg"
    rm -rf "$out/run"
    "$bin" --quiet --threads "$threads" run "$scenario" --out "$out/run" > /dev/null
    wall=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['wall_seconds'])" "$out/run/summary.json")
    echo "$cfg|$wall" | tee -a "$out/times.txt"
  done
done
python3 - "$out/times.txt" <<'PY'
import statistics, sys
runs = {}
for line in open(sys.argv[1]):
    cfg, wall = line.rstrip("\n").rsplit("|", 1)
    runs.setdefault(cfg, []).append(float(wall))
base = None
for cfg, walls in runs.items():
    m = statistics.median(walls)
    base = base or m
    print(f"{cfg}: median {m:.1f} s of {len(walls)} (ratio to the first {m / base:.2f})")
PY
