#!/usr/bin/env bash
# DEM throughput of two grainhodge binaries side by side (issue 18's acceptance: ratio >= 0.98):
# `grainhodge bench` on the same packing, one thread, alternately in ABBA order so that drifts of
# the machine's speed fall on both, ROUNDS rounds; prints each run and the medians, the ratio of
# the medians (NEW / BASE throughput) and the median of the per-round ratios.
#
#   bench/dem_ab.sh BASE_BINARY NEW_BINARY [ROUNDS=15] [STEPS=3000] [PACKING=tests/data/packing_10k.csv]
# Environment: THREADS (default 1).
set -euo pipefail
[ $# -ge 2 ] || { sed -n '2,7p' "$0"; exit 2; }
base=$1 new=$2 rounds=${3:-15} steps=${4:-3000}
packing=${5:-$(dirname "$0")/../tests/data/packing_10k.csv}
rate() { "$1" --threads "${THREADS:-1}" bench --packing "$packing" --steps "$steps" | sed -n 's/^particle-steps\/s: //p'; }
out=$(mktemp)
for ((k = 1; k <= rounds; k++)); do
  if ((k % 2)); then order="base new"; else order="new base"; fi
  for which in $order; do
    if [ "$which" = base ]; then r=$(rate "$base"); else r=$(rate "$new"); fi
    echo "$k $which $r" | tee -a "$out"
  done
done
python3 - "$out" <<'PY'
import statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
rate = {w: [float(r) for k, x, r in rows if x == w] for w in ("base", "new")}
per_round = [n / b for b, n in zip(rate["base"], rate["new"])]
mb, mn = statistics.median(rate["base"]), statistics.median(rate["new"])
print(f"base median {mb:.4g} particle-steps/s, new median {mn:.4g} ({len(per_round)} rounds)")
print(f"throughput ratio new/base: medians {mn / mb:.3f}, maxima {max(rate['new']) / max(rate['base']):.3f}, "
      f"median of per-round ratios {statistics.median(per_round):.3f}")
PY
rm -f "$out"
