#!/usr/bin/env bash
# The roofline of the DEM step (issue 25; docs/performance.md, "Roofline"): where each phase of
# the step (pair contacts, wall contacts, the spheres' damping and integration, the walls, the
# neighbour lists) stands against this machine's bandwidth and arithmetic peak, on one thread.
#   bash bench/roofline.sh [PACKING] [STEPS]     (default tests/data/packing_10k.csv 2000)
# Needs perf and valgrind (Debian: linux-perf, valgrind; not in setup.sh: this is a developer's
# measurement). What it does:
#   1. build-prof/: the same Release build with -g added (GCC's code does not change with -g;
#      the debug information maps each instruction to its inline chain, hence to its phase);
#   2. bench_machine: bandwidth by working set, peak flop rate (one thread);
#   3. perf record (cpu-clock samples, PERF_FREQ per second) of `grainhodge bench --threads 1`;
#   4. callgrind with this machine's L1 and L2 as its two cache levels, collecting inside
#      Engine::step only, CG_STEPS steps (default 300: valgrind is ~50× slower);
#   5. bench/roofline.py: the tables.
# The machine should be idle: the perf run measures time. Results go to OUT (default out/roofline).
set -euo pipefail
cd "$(dirname "$0")/.."
PACKING=${1:-tests/data/packing_10k.csv}
STEPS=${2:-2000}
CG_STEPS=${CG_STEPS:-300}
PERF_FREQ=${PERF_FREQ:-4000}
OUT=${OUT:-out/roofline}
PROF=${PROF:-build-prof}
mkdir -p "$OUT"
if [ ! -f "$PROF/CMakeCache.txt" ]; then
  cmake -S . -B "$PROF" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS=-g -DGH_ARCH="${GH_ARCH:-}" > "$OUT/cmake.log"
fi
cmake --build "$PROF" -j"$(nproc)" --target grainhodge bench_machine > "$OUT/build.log"
GH="$PROF/apps/grainhodge/grainhodge"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive

"$PROF/bench/bench_machine" --benchmark_format=json --benchmark_min_time=0.2 > "$OUT/machine.json" 2> "$OUT/machine.log"
"$GH" --threads 1 bench --packing "$PACKING" --steps "$STEPS" | tee "$OUT/bench.txt"
perf record -q -e cpu-clock -F "$PERF_FREQ" -o "$OUT/perf.data" -- "$GH" --threads 1 bench --packing "$PACKING" --steps "$STEPS" > "$OUT/bench_perf.txt"
perf script -i "$OUT/perf.data" --no-demangle -F ip,sym,symoff,dso > "$OUT/perf.txt" 2> /dev/null
# L1: 48 KiB, 12-way; L2 as callgrind's last level: 1 MiB, 8-way (getconf -a | grep CACHE).
valgrind --tool=callgrind --dump-instr=yes --cache-sim=yes --I1=32768,8,64 --D1=49152,12,64 --LL=1048576,8,64 \
  --toggle-collect='gh::dem::Engine::step()' --callgrind-out-file="$OUT/callgrind.out" \
  "$GH" --threads 1 bench --packing "$PACKING" --steps "$CG_STEPS" > "$OUT/bench_callgrind.txt" 2> "$OUT/callgrind.log"

n=$(sed -n 's/^grainhodge N=\([0-9]*\) .*/\1/p' "$OUT/bench.txt")
ps=$(sed -n 's/^particle-steps\/s: //p' "$OUT/bench.txt")
/usr/bin/python3 bench/roofline.py --binary "$GH" --callgrind "$OUT/callgrind.out" --perf-script "$OUT/perf.txt" \
  --machine "$OUT/machine.json" --perf-frequency "$PERF_FREQ" \
  --perf-particle-steps "$((n * (STEPS + 100)))" --callgrind-particle-steps "$((n * (CG_STEPS + 100)))" \
  --bench-ns "$(/usr/bin/python3 -c "print(1e9 / $ps)")" | tee "$OUT/roofline.md"

# 6. One thread's throughput as the working set grows past L2 and L3: the packing tiled 2×2×2 and
#    4×4×4 (scripts/tile_packing.py), the same bench on each (Release build, not the profiled one).
{
echo
echo "# Throughput by size (one thread, about the same particle-steps each)"
echo "| spheres | engine bytes | ns per particle-step |"
echo "|---|---|---|"
for t in 1 2 4; do
  p="$PACKING"
  if [ "$t" != 1 ]; then p="$OUT/tiled_$t.csv"; /usr/bin/python3 scripts/tile_packing.py "$PACKING" $t $t $t "$p" > /dev/null; fi
  build/apps/grainhodge/grainhodge --threads 1 bench --packing "$p" --steps "$((STEPS / (t * t * t) + 50))" > "$OUT/size_$t.txt"
  /usr/bin/python3 - "$OUT/size_$t.txt" <<'PY'
import re, sys
t = open(sys.argv[1]).read()
n = int(re.search(r"N=(\d+)", t).group(1))
b = float(re.search(r"engine memory: (\S+) bytes", t).group(1))
ps = float(re.search(r"particle-steps/s: (\S+)", t).group(1))
print(f"| {n} | {b * n / 2**20:.0f} MiB | {1e9 / ps:.1f} |")
PY
done
} | tee -a "$OUT/roofline.md"
