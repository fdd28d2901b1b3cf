#!/usr/bin/env bash
# The paper's test on an ensemble of specimens (issue 20; docs/validation.md "Ensemble"):
#   bash scripts/ensemble_study.sh [OUT]            (default runs/ensemble)
# For each seed in SEEDS (default "1 2 3 4"): the specimen of examples/specimen_paper.toml with
# that seed (OUT/seed_N/specimen; seed 1 reuses runs/specimen_paper when it exists, which is the
# same file's specimen), the test of examples/plane_strain_paper.toml on it (OUT/seed_N/run, to
# ε1 = 30 %; an interrupted run is resumed from its checkpoint) and `grainhodge analyze` on the
# run. A seed whose step is done (its specimen.csv, summary.json, analysis/summary.json) is not
# redone. Then scripts/ensemble_table.py writes OUT/ensemble.md (the table) and
# OUT/ensemble.png (every curve).
# Environment: GH (the program, default build/apps/grainhodge/grainhodge), SEEDS, JOBS (seeds
# run at the same time, one thread each; default 2), PYTHON (default /usr/bin/python3), SPECIMEN
# and TEST (the specimen and scenario files, default examples/specimen_paper.toml and
# examples/plane_strain_paper.toml; the 2D ensemble: examples/specimen_2d.toml and
# examples/plane_strain_2d.toml, about 30 s per seed). E0, INERTIAL and FINAL_STRAIN, when set,
# replace the specimen file's e0 and the test file's inertial_number and final_strain (the rate
# study on the paper's specimen: INERTIAL=2.5e-4 FINAL_STRAIN=0.045; a looser specimen: E0=0.59).
# Time: about 45 min per seed with one thread on an idle core (specimen 12 min, test 32 min).
set -euo pipefail
cd "$(dirname "$0")/.."
export GH=${GH:-build/apps/grainhodge/grainhodge}
SEEDS=${SEEDS:-1 2 3 4}
JOBS=${JOBS:-2}
PYTHON=${PYTHON:-/usr/bin/python3}
export SPECIMEN=${SPECIMEN:-examples/specimen_paper.toml} TEST=${TEST:-examples/plane_strain_paper.toml}
export E0=${E0:-} INERTIAL=${INERTIAL:-} FINAL_STRAIN=${FINAL_STRAIN:-}
export OUT=${1:-runs/ensemble}
mkdir -p "$OUT"

one_seed() {
  local seed=$1 dir="$OUT/seed_$1"
  mkdir -p "$dir"
  if [ ! -f "$dir/specimen/specimen.csv" ]; then
    if [ "$seed" = 1 ] && [ "$SPECIMEN" = examples/specimen_paper.toml ] && [ -z "${E0:-}" ] && [ -f runs/specimen_paper/specimen.csv ]; then
      mkdir -p "$dir/specimen" && cp runs/specimen_paper/specimen.* "$dir/specimen/"
    else
      sed -e "s/^seed = .*/seed = $seed/" ${E0:+-e "s/^e0 = .*/e0 = $E0/"} "$SPECIMEN" > "$dir/specimen.toml"
      "$GH" --threads 1 --quiet specimen "$dir/specimen.toml" --out "$dir/specimen" --force
    fi
  fi
  if [ ! -f "$dir/run/summary.json" ]; then
    if [ -f "$dir/run/checkpoint.bin" ]; then
      "$GH" --threads 1 --quiet run --resume "$dir/run"
    else
      # The example's packing path, relative to the example, replaced by this seed's.
      sed -e "s|^packing = .*|packing = \"specimen/specimen.csv\"|" ${INERTIAL:+-e "s/^inertial_number = .*/inertial_number = $INERTIAL/"} \
        ${FINAL_STRAIN:+-e "s/^final_strain = .*/final_strain = $FINAL_STRAIN/"} "$TEST" > "$dir/test.toml"
      "$GH" --threads 1 --quiet run "$dir/test.toml" --out "$dir/run" --force
    fi
  fi
  [ -f "$dir/run/analysis/summary.json" ] || "$GH" --threads 1 --quiet analyze "$dir/run"
  echo "ensemble_study: seed $seed done"
}
export -f one_seed
for s in $SEEDS; do echo "$s"; done | xargs -P "$JOBS" -I{} bash -c 'one_seed {} > "$OUT/seed_{}.log" 2>&1 || { echo "ensemble_study: seed {} failed (see $OUT/seed_{}.log)"; exit 255; }'
"$PYTHON" scripts/ensemble_table.py "$OUT"
