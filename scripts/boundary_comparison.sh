#!/usr/bin/env bash
# Issue 9's comparison, reported in docs/validation.md: one specimen, four tests —
# plane strain and triaxial, each with the flexible membrane and with rigid servo walls.
#   bash scripts/boundary_comparison.sh [OUT]           (default runs/boundary_comparison)
# The specimen is the 10 000-sphere YADE packing tests/data/packing_10k.csv (its '# box' line
# gives the initial boundaries), the material the paper's (Material{} defaults), σc = 200 kPa, the top
# plate at the paper run's inertial number I = 1e-3, to ε1 = 25 %. Each run is the same scenario file
# but for test.type and test.lateral_boundary, written to OUT/<name>.toml; a run whose summary.json
# exists is skipped, an interrupted one resumed. Then `grainhodge analyze` on each and the figure
# OUT/comparison.{png,pdf} with the table OUT/comparison.{json,md} (scripts/compare_runs.py). A run
# the watchdog stops (e.g. a specimen that collapses) is compared up to where it stopped, its
# reason taken from OUT/<name>.log; the script then exits 1.
# Environment: GH (default build/apps/grainhodge/grainhodge), JOBS (runs at once, default 2),
# PACKING (default tests/data/packing_10k.csv), FINAL_STRAIN (default 0.25).
set -euo pipefail
cd "$(dirname "$0")/.."
GH=$(realpath "${GH:-build/apps/grainhodge/grainhodge}")
JOBS=${JOBS:-2}
OUT=${1:-runs/boundary_comparison}
PACKING=$(realpath "${PACKING:-tests/data/packing_10k.csv}")
FINAL_STRAIN=${FINAL_STRAIN:-0.25}
mkdir -p "$OUT"

write_scenario() {  # NAME TYPE BOUNDARY
  cat > "$OUT/$1.toml" <<EOF
# Written by scripts/boundary_comparison.sh: $2 with $3 on $(basename "$PACKING").
[specimen]
packing = "$PACKING"

[test]
type = "$2"
lateral_boundary = "$3"
confining_stress = 200e3
inertial_number = 1e-3
final_strain = $FINAL_STRAIN

[output]
interval_strain = 0.001
snapshot_interval = 0.05
increment_window = 0.005
paraview = false

[consolidation]
# The packing is dense and at 200 kPa already (YADE's frictionless compaction): consolidate with
# the test material only.
frictionless = false
EOF
}

run_one() {  # NAME
  local dir="$OUT/$1"
  local rc=0
  if [ -f "$dir/summary.json" ]; then
    echo "boundary_comparison: $1 done already"
  elif [ -f "$dir/checkpoint.bin" ] && [ -f "$dir/timeseries.csv" ]; then
    "$GH" --quiet --threads 1 run --resume "$dir" > "$OUT/$1.log" 2>&1 || rc=$?
  else
    "$GH" --quiet --threads 1 run "$OUT/$1.toml" --out "$dir" --force > "$OUT/$1.log" 2>&1 || rc=$?
  fi
  if [ "$rc" -ne 0 ]; then
    echo "boundary_comparison: $1 stopped: $(tail -n 1 "$OUT/$1.log")" >&2
    return "$rc"
  fi
  [ -d "$dir/analysis" ] || "$GH" --quiet analyze "$dir" >> "$OUT/$1.log" 2>&1
  echo "boundary_comparison: $1 finished"
}

names=()
for type in plane_strain triaxial; do
  for boundary in membrane servo_walls; do
    write_scenario "${type}_${boundary}" "$type" "$boundary"
    names+=("${type}_${boundary}")
  done
done
failed=0
running=0
for name in "${names[@]}"; do
  run_one "$name" &
  running=$((running + 1))
  if [ "$running" -ge "$JOBS" ]; then
    wait -n || failed=1
    running=$((running - 1))
  fi
done
while [ "$running" -gt 0 ]; do
  wait -n || failed=1
  running=$((running - 1))
done
runs=(); for name in "${names[@]}"; do [ -f "$OUT/$name/timeseries.csv" ] && runs+=("$OUT/$name"); done
scripts/compare_runs.py --out "$OUT" "${runs[@]}"
exit "$failed"
