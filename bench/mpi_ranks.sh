#!/usr/bin/env bash
# The distributed step against one process, side by side (issue 21's speed acceptance), with
# `grainhodge bench` on the same packing, alternately in ABBA order for ROUNDS rounds:
#   A: one process, one thread            against  B: one MPI rank (mpiexec -n 1), one thread
#   C: one process, two threads           against  D: two MPI ranks, one thread each
# Prints every run, the medians and the ratios B/A and D/C (of the medians and the median of the
# per-round ratios). Run it on an otherwise idle machine.
#
#   bench/mpi_ranks.sh [ROUNDS=7] [STEPS=3000] [PACKING=tests/data/packing_10k.csv] [GRAINHODGE=build/apps/grainhodge/grainhodge]
set -euo pipefail
rounds=${1:-7} steps=${2:-3000}
here=$(cd "$(dirname "$0")" && pwd)
packing=${3:-$here/../tests/data/packing_10k.csv}
gh=${4:-$here/../build/apps/grainhodge/grainhodge}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_WAIT_POLICY=passive
rate() {  # ranks (0: no mpiexec), threads
  local cmd=("$gh" --threads "$2" bench --packing "$packing" --steps "$steps")
  if [ "$1" -gt 0 ]; then cmd=(mpiexec --oversubscribe -n "$1" "${cmd[@]}"); fi
  "${cmd[@]}" | sed -n 's/^particle-steps\/s: //p'
}
out=$(mktemp)
for ((k = 1; k <= rounds; k++)); do
  if ((k % 2)); then order="A B C D"; else order="D C B A"; fi
  for which in $order; do
    case $which in
      A) r=$(rate 0 1) ;;
      B) r=$(rate 1 1) ;;
      C) r=$(rate 0 2) ;;
      D) r=$(rate 2 1) ;;
    esac
    echo "$k $which $r" | tee -a "$out"
  done
done
/usr/bin/python3 - "$out" <<'PY'
import statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
rate = {w: [float(r) for k, x, r in rows if x == w] for w in "ABCD"}
med = {w: statistics.median(v) for w, v in rate.items()}
names = {"A": "1 process x 1 thread", "B": "1 rank x 1 thread", "C": "1 process x 2 threads", "D": "2 ranks x 1 thread"}
for w in "ABCD":
    print(f"{names[w]:24s} median {med[w]:.4g} particle-steps/s ({len(rate[w])} runs)")
for new, base in (("B", "A"), ("D", "C")):
    per_round = statistics.median(n / b for n, b in zip(rate[new], rate[base]))
    print(f"{names[new]} / {names[base]}: medians {med[new] / med[base]:.3f}, median of per-round ratios {per_round:.3f}")
PY
rm -f "$out"
