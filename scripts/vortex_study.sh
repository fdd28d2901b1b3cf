#!/usr/bin/env bash
# The vortex study of issue 17 on a paper run (docs/vortices.md §11 fixes the primary analysis;
# everything else is a sensitivity check): for every snapshot label, increment window and field,
# `grainhodge hhd` with the null model's surrogates and `grainhodge vortices` with the calibrated
# threshold, then `grainhodge analyze` for each field and window (its precursor table), and a
# summary table of counts, expected false vortices and sizes (scripts/vortex_study.py), and the
# figures of each field and window (Figs. 4, 5 and the precursor, `grainhodge report --vortices`).
#
#   bash scripts/vortex_study.sh [RUN_DIR]        (default runs/plane_strain_paper)
# Environment (defaults: the primary analysis):
#   STRAINS  snapshot labels (default "0.0150 0.0300 0.0500 0.1000 0.2000")
#   WINDOWS  increments: step counts of output.increment_steps, or 0 for the strain window (default "1")
#   FIELDS   raw, affine, local (default "local")
#   NULL_N   surrogates (default 20); GH, THREADS (default 2), HHD_PADDING (default the paper's)
#   DIM      3 (default), or 2 for the run of a 2D layer (`hhd --dim 2`; one section)
#   COHERENCE  1 (default): for a window of k steps, also the k steps before it (`--increment 2k:k`,
#            which needs 2k in output.increment_steps) and the share of vortices found again there
#            against a position-shuffled null (`vortices --compare`); 0: not
#   STUDY    the results' folder (default RUN_DIR/study; another one for a sensitivity check of the
#            padding, e.g. STUDY=RUN_DIR/study_sigma_R HHD_PADDING="... --virtual-radius 0.24")
# Results go to STUDY/<field>_w<window>/{hhd,vortices,analysis,figures}/ and STUDY/summary.md.
set -euo pipefail
cd "$(dirname "$0")/.."
GH=${GH:-build/apps/grainhodge/grainhodge}
THREADS=${THREADS:-2}
RUN=${1:-runs/plane_strain_paper}
STRAINS=${STRAINS:-"0.0150 0.0300 0.0500 0.1000 0.2000"}
WINDOWS=${WINDOWS:-1}
FIELDS=${FIELDS:-local}
NULL_N=${NULL_N:-20}
COHERENCE=${COHERENCE:-1}
DIM=${DIM:-3}
STUDY=${STUDY:-$RUN/study}
read -r -a PADDING <<< "${HHD_PADDING:---virtual-distance 0.05 --virtual-spacing 0.001 --virtual-radius 0.08}"
gh() { "$GH" --threads "$THREADS" "$@"; }
for field in $FIELDS; do
  for w in $WINDOWS; do
    dir="$STUDY/${field}_w$w"
    inc=(); [ "$w" != 0 ] && inc=(--increment "$w")
    for e in $STRAINS; do
      label="eps_$e"
      [ -f "$dir/vortices/$label/extrema.csv" ] && continue
      echo "vortex_study: $field, window $w, $label" >&2
      compare=()
      if [ "$COHERENCE" = 1 ] && [ "$w" != 0 ]; then
        prev="$dir/before/$label"
        gh --quiet hhd --input "$RUN/snapshots/$label.csv" --out "$prev/hhd" --increment "$((2 * w)):$w" --field "$field" \
          --null "$NULL_N" --cells specimen --no-paraview --dim "$DIM" "${PADDING[@]}"
        gh --quiet vortices --hhd "$prev/hhd" --out "$prev/vortices"
        rm -f "$prev/hhd/cells.csv" "$prev/hhd/nodes.csv" "$prev/hhd/null.csv"
        compare=(--compare "$prev/vortices")
      fi
      gh --quiet hhd --input "$RUN/snapshots/$label.csv" --out "$dir/hhd/$label" "${inc[@]}" --field "$field" \
        --null "$NULL_N" --cells specimen --no-paraview --dim "$DIM" "${PADDING[@]}"
      gh --quiet vortices --hhd "$dir/hhd/$label" --out "$dir/vortices/$label" "${compare[@]}"
      rm -f "$dir/hhd/$label/cells.csv" "$dir/hhd/$label/nodes.csv" "$dir/hhd/$label/null.csv"  # GBs at the paper's padding
    done
    gh --quiet analyze "$RUN" --vortices "$dir/vortices" --out "$dir/analysis"
    gh --quiet report "$RUN" --vortices "$dir/vortices" --analysis "$dir/analysis" --out "$dir/figures"
  done
done
/usr/bin/python3 scripts/vortex_study.py "$STUDY" > "$STUDY/summary.md"
cat "$STUDY/summary.md"
