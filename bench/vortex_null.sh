#!/usr/bin/env bash
# Issue 17's speed target: the primary vortex analysis of one paper-run snapshot (docs/vortices.md
# §11: field local, the 1-step increment, N = 20 surrogates, the paper's padding D = 50 mm,
# s = 1 mm, R = 80 mm) takes ≤ 10 min on 2 cores. Runs `grainhodge hhd` and `grainhodge vortices`
# on it and prints wall time and peak RSS of each (/usr/bin/time) and the HHD's stage times.
#
#   bench/vortex_null.sh SNAPSHOT [N] [INCREMENT]
#     SNAPSHOT   a snapshot CSV of the paper run (runs/plane_strain_paper/snapshots/eps_0.0300.csv)
#     N          surrogates (default 20)
#     INCREMENT  the k-step increment to decompose (default 1; 0: the strain window dx,dy,dz)
# Environment: GH (default build/apps/grainhodge/grainhodge), THREADS (default 2), OUT (scratch),
# PADDING (default the paper's), HHD_ARGS (further hhd options, e.g. --null-tolerance 1e-10).
set -euo pipefail
cd "$(dirname "$0")/.."
SNAP=${1:?usage: bench/vortex_null.sh SNAPSHOT [N] [INCREMENT]}
N=${2:-20}
K=${3:-1}
GH=${GH:-build/apps/grainhodge/grainhodge}
THREADS=${THREADS:-2}
OUT=${OUT:-/tmp/gh_vortex_null}
read -r -a HHD_EXTRA <<< "${HHD_ARGS:-}"
read -r -a PADDING <<< "${PADDING:---virtual-distance 0.05 --virtual-spacing 0.001 --virtual-radius 0.08}"
inc=(); [ "$K" != 0 ] && inc=(--increment "$K")
rm -rf "$OUT"; mkdir -p "$OUT"
/usr/bin/time -f "hhd: %e s wall, %M KB peak RSS" "$GH" --quiet --threads "$THREADS" hhd --input "$SNAP" --out "$OUT/hhd" \
  "${inc[@]}" --field local --null "$N" --cells specimen --no-paraview "${PADDING[@]}" "${HHD_EXTRA[@]}" 2> "$OUT/hhd.time" || { cat "$OUT/hhd.time"; exit 1; }
tail -1 "$OUT/hhd.time"
/usr/bin/time -f "vortices: %e s wall, %M KB peak RSS" "$GH" --threads "$THREADS" vortices --hhd "$OUT/hhd" --out "$OUT/vortices" \
  > "$OUT/vortices.log" 2> "$OUT/vortices.time" || { cat "$OUT/vortices.time"; exit 1; }
tail -1 "$OUT/vortices.time"
cat "$OUT/vortices.log"
/usr/bin/python3 - "$OUT/hhd/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print("hhd stages [s]:", ", ".join(f"{k} {v:.1f}" for k, v in s["seconds"].items()))
print("nodes", s.get("nodes", s.get("counts", {})))
PY
