#!/usr/bin/env bash
# Side-by-side DEM throughput: grainhodge (1, 2 threads), LAMMPS (1, 2 ranks) and YADE on the same packing, interleaved so that
# machine noise hits all three alike; prints each run and the median of each code.
#   bash bench/compare.sh [PACKING] [STEPS] [REPEATS]
# Needs `bash scripts/setup.sh --compare` (Debian's yade and lammps). GH_EXTRA=binary: a second
# grainhodge build (e.g. -DGH_NATIVE=ON) measured in the same rounds, as ghx1 and ghx2.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
packing=$(realpath "${1:-$here/tests/data/packing_10k.csv}")  # absolute: YADE runs in the scripts folder
steps=${2:-1000}
repeats=${3:-3}
gh=$here/build/apps/grainhodge/grainhodge
shared=$here/../shared/bench  # the side-by-side scripts (not part of a clone)
export OMP_WAIT_POLICY=passive
declare -A runs
rate() { awk '/particle-steps\/s:/{print $2}' | tail -1; }
for ((i = 1; i <= repeats; i++)); do
  for threads in 1 2; do
    r=$(OMP_NUM_THREADS=$threads "$gh" --threads "$threads" bench --packing "$packing" --steps "$steps" | rate)
    echo "grainhodge threads=$threads run=$i particle-steps/s=$r"; runs[gh$threads]+="$r "
    if [ -n "${GH_EXTRA:-}" ]; then
      r=$(OMP_NUM_THREADS=$threads "$GH_EXTRA" --threads "$threads" bench --packing "$packing" --steps "$steps" | rate)
      echo "grainhodge-extra threads=$threads run=$i particle-steps/s=$r"; runs[ghx$threads]+="$r "
    fi
  done
  if command -v lmp > /dev/null; then
    r=$(bash "$here/../shared/bench/lammps_throughput.sh" "$packing" "$steps" 1 | rate)
    echo "lammps ranks=1 run=$i particle-steps/s=$r"; runs[lammps]+="$r "
    r=$(bash "$here/../shared/bench/lammps_throughput.sh" "$packing" "$steps" 2 | rate)
    echo "lammps ranks=2 run=$i particle-steps/s=$r"; runs[lammps2]+="$r "
  fi
  if command -v yade > /dev/null; then
    r=$( (cd "$shared" && PACKING="$packing" STEPS="$steps" OMP_NUM_THREADS=1 yade -n -x -j1 yade_throughput.py 2>/dev/null) | rate)
    echo "yade threads=1 run=$i particle-steps/s=$r"; runs[yade]+="$r "
  fi
done
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
echo "--- medians (particle-steps/s) ---"
for k in gh1 gh2 ghx1 ghx2 lammps lammps2 yade; do
  [ -n "${runs[$k]:-}" ] && echo "$k $(echo "${runs[$k]}" | median)"
done
