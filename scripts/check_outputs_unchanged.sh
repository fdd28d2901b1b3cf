#!/usr/bin/env bash
# Checks that a change leaves the outputs byte for byte as they were (issue 18's acceptance): runs
# a base and a new grainhodge binary on
#   1. the built-in demo (`grainhodge run --out DIR`: specimen, plane strain run, HHD, vortices,
#      analysis, figures: the figures are matplotlib's and carry dates, so they are not compared),
#   2. the first 2 % of examples/plane_strain_servo_10k.toml (time series, snapshots, ParaView
#      series), then `hhd` (default padding) and `vortices` of its ε1 = 2 % snapshot,
# with one thread each, and compares every file they wrote: CSV and text with `cmp`; HDF5 (.h5)
# by content with `h5diff` (Debian hdf5-tools; HDF5 stores each object's write time, so the bytes
# differ between any two runs); JSON with its timing fields dropped and the two output folders'
# paths made equal. checkpoint.bin (it holds the wall time so far) and log files are not compared.
#
#   scripts/check_outputs_unchanged.sh BASE [NEW]
#     BASE  a grainhodge binary, or a git revision: built into $WORK/base-build (Release, the
#           grainhodge target only; about 6 minutes on 2 cores)
#     NEW   a grainhodge binary (default build/apps/grainhodge/grainhodge)
# Environment: WORK (scratch folder, default /tmp/gh_unchanged), COMPARE_ONLY=1 (compare the
# outputs already in WORK without running again).
# Exit 0 if every file is the same, 1 with the list of differing files otherwise.
set -euo pipefail
cd "$(dirname "$0")/.."
BASE=${1:?usage: scripts/check_outputs_unchanged.sh BASE [NEW]}
NEW=$(realpath "${2:-build/apps/grainhodge/grainhodge}")
WORK=${WORK:-/tmp/gh_unchanged}
mkdir -p "$WORK"
WORK=$(realpath "$WORK")

if [ ! -x "$BASE" ]; then
  src="$WORK/base-src"
  rm -rf "$src"
  git worktree add --detach "$src" "$BASE" > /dev/null
  trap 'git worktree remove --force "$src"' EXIT
  cmake -S "$src" -B "$WORK/base-build" -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null
  cmake --build "$WORK/base-build" --target grainhodge_cli -j2 > /dev/null
  BASE="$WORK/base-build/apps/grainhodge/grainhodge"
fi
BASE=$(realpath "$BASE")

servo_toml="$WORK/servo_2pc.toml"
sed -e "s|^packing = .*|packing = \"$PWD/tests/data/packing_10k.csv\"|" -e 's|^final_strain = .*|final_strain = 0.02|' \
  examples/plane_strain_servo_10k.toml > "$servo_toml"

run_all() {  # binary, output folder
  local gh=$1 out=$2
  rm -rf "$out"
  mkdir -p "$out"
  "$gh" --quiet --threads 1 run --out "$out/demo" > /dev/null
  "$gh" --quiet --threads 1 run "$servo_toml" --out "$out/servo" > /dev/null
  "$gh" --quiet --threads 1 hhd --input "$out/servo/snapshots/eps_0.0200.csv" --out "$out/servo/hhd" > /dev/null
  "$gh" --quiet --threads 1 vortices --hhd "$out/servo/hhd" --out "$out/servo/vortices" > /dev/null
}
if [ "${COMPARE_ONLY:-0}" != 1 ]; then
  echo "base: $BASE"
  run_all "$BASE" "$WORK/base"
  echo "new:  $NEW"
  run_all "$NEW" "$WORK/new"
fi

# JSON without its timing and memory fields, with the output folder's path replaced.
strip_json() {  # file, the run folder it belongs to
  /usr/bin/python3 - "$1" "$2" <<'PY'
import json, sys
root = sys.argv[2]
def clean(v):
    if isinstance(v, dict):
        return {k: clean(x) for k, x in v.items()
                if not (k in ("seconds", "peak_rss_gb", "peak_rss_gb_after") or k.endswith("seconds") or k.endswith("_s"))}
    if isinstance(v, list):
        return [clean(x) for x in v]
    if isinstance(v, str):
        return v.replace(root, "RUN")
    return v
print(json.dumps(clean(json.load(open(sys.argv[1]))), sort_keys=True, indent=1))
PY
}
have_h5diff=0
command -v h5diff > /dev/null && have_h5diff=1
differ=0 files=0 skipped=0
while IFS= read -r -d '' f; do
  rel=${f#"$WORK/base/"}
  files=$((files + 1))
  if [ ! -f "$WORK/new/$rel" ]; then
    echo "missing in new: $rel"; differ=$((differ + 1)); continue
  fi
  case "$rel" in
    *.json)
      cmp -s <(strip_json "$f" "$WORK/base") <(strip_json "$WORK/new/$rel" "$WORK/new") || { echo "differs: $rel"; differ=$((differ + 1)); } ;;
    *.h5)
      if [ "$have_h5diff" = 1 ]; then
        h5diff -q "$f" "$WORK/new/$rel" > /dev/null 2>&1 || { echo "differs: $rel"; differ=$((differ + 1)); }
      else
        skipped=$((skipped + 1))
      fi ;;
    *)
      cmp -s "$f" "$WORK/new/$rel" || { echo "differs: $rel"; differ=$((differ + 1)); } ;;
  esac
done < <(find "$WORK/base" -type f ! -name '*.log' ! -name checkpoint.bin ! -path '*/figures/*' -print0 | sort -z)
extra=$(cd "$WORK/new" && find . -type f ! -name '*.log' ! -name checkpoint.bin ! -path '*/figures/*' | while read -r f; do [ -f "$WORK/base/$f" ] || echo "$f"; done)
[ -z "$extra" ] || { echo "only in new:"; echo "$extra"; differ=$((differ + 1)); }
echo "$files files compared, $differ differ"
[ "$skipped" = 0 ] || echo "$skipped HDF5 files not compared: h5diff is missing (apt-get install hdf5-tools)"
[ "$differ" = 0 ]
