#!/usr/bin/env bash
# The paper's test end to end, as reported in docs/validation.md:
#   bash scripts/paper_validation.sh [RUN_DIR]        (default runs/plane_strain_paper)
# 1-2. unless RUN_DIR/summary.json exists: the specimen (examples/specimen_paper.toml, unless
#    runs/specimen_paper/specimen.csv exists) and the plane strain test
#    (examples/plane_strain_paper.toml; an interrupted run is resumed from its checkpoint);
# 3. the HHD of every snapshot's increments, the vortices, the analysis and the figures.
# Environment: GH (the program, default build/apps/grainhodge/grainhodge), THREADS (default 1),
# HHD_PADDING (the hhd command's padding options; default the paper's D = 50 mm, s = 1 mm,
# R = 80 mm, about 5.6 million virtual nodes and minutes per snapshot), SNAPSHOTS (the ε1 labels to
# decompose, e.g. "0.0150 0.0300 0.0500"; default every snapshot).
set -euo pipefail
cd "$(dirname "$0")/.."
GH=${GH:-build/apps/grainhodge/grainhodge}
THREADS=${THREADS:-1}
RUN=${1:-runs/plane_strain_paper}
read -r -a PADDING <<< "${HHD_PADDING:---virtual-distance 0.05 --virtual-spacing 0.001 --virtual-radius 0.08}"
gh() { "$GH" --threads "$THREADS" "$@"; }

if [ ! -f "$RUN/summary.json" ]; then
  if [ -f "$RUN/checkpoint.bin" ]; then
    gh run --resume "$RUN"
  else
    [ -f runs/specimen_paper/specimen.csv ] || gh specimen examples/specimen_paper.toml --out runs/specimen_paper
    gh run examples/plane_strain_paper.toml --out "$RUN"
  fi
fi
if [ -n "${SNAPSHOTS:-}" ]; then
  snaps=(); for e in $SNAPSHOTS; do snaps+=("$RUN/snapshots/eps_$e.csv"); done
else
  snaps=("$RUN"/snapshots/eps_*.csv)
fi
for snap in "${snaps[@]}"; do
  label=$(basename "$snap" .csv)
  [ "$label" = eps_0.0000 ] && continue  # no increment at ε1 = 0
  [ -f "$RUN/vortices/$label/extrema.csv" ] && continue
  gh --quiet hhd --input "$snap" --out "$RUN/hhd/$label" "${PADDING[@]}" --cells specimen --no-paraview
  gh --quiet vortices --hhd "$RUN/hhd/$label" --out "$RUN/vortices/$label"
done
gh analyze "$RUN"
gh report "$RUN"
echo "paper_validation: figures in $RUN/figures"
