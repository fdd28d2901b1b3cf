#!/usr/bin/env bash
# HHD scaling table (docs/performance.md, HHD section): the whole `grainhodge hhd` command on the
# real-packing inputs of bench/hhd_input.py, from 10^4 to ~6·10^6 nodes, with wall time and peak
# RSS from /usr/bin/time and the stage times and stage peak RSS from summary.json.
#
#   bench/hhd_scaling.sh [GH] [RUNS] [GH_BASE]
#     GH       the grainhodge binary (default build/apps/grainhodge/grainhodge)
#     RUNS     runs per case for the cases below 10^6 nodes (default 3; medians are printed);
#              the paper-padding case (s = 1 mm) runs once
#     GH_BASE  optional second binary, run case by case alternately with GH (same load)
# Environment: OMP_NUM_THREADS (default 2), CASES (default "10k 56k pad4 pad2 pad1"), OUT (scratch dir).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
GH=${1:-build/apps/grainhodge/grainhodge}
RUNS=${2:-3}
GH_BASE=${3:-}
OUT=${OUT:-/tmp/gh_hhd_scaling}
CASES=${CASES:-"10k 56k pad4 pad2 pad1"}
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}
mkdir -p "$OUT"
[ -f "$OUT/p10k.csv" ] || python3 "$here/hhd_input.py" --packing "$here/../tests/data/packing_10k.csv" --tiles 1 1 1 --box 0 0 0 --out "$OUT/p10k.csv"
[ -f "$OUT/p56k.csv" ] || python3 "$here/hhd_input.py" --packing "$here/../tests/data/packing_10k.csv" --out "$OUT/p56k.csv"

args_of() {
  case $1 in
    10k) echo "--input $OUT/p10k.csv --no-virtual" ;;
    56k) echo "--input $OUT/p56k.csv --no-virtual" ;;
    pad4) echo "--input $OUT/p56k.csv --virtual-spacing 0.004" ;;
    pad2) echo "--input $OUT/p56k.csv --virtual-spacing 0.002" ;;
    pad1) echo "--input $OUT/p56k.csv" ;;  # the paper's defaults: D = 50 mm, s = 1 mm, R = 80 mm
  esac
}

# One run: prints "label case wall_s rss_gb nodes cells read pad mesh assemble solve fields output its cpu_s".
one() {
  local label=$1 bin=$2 case=$3 dir="$OUT/run_$1_$3"
  rm -rf "$dir"
  # shellcheck disable=SC2046
  /usr/bin/time -f "%e %M %U %S" -o "$OUT/time.txt" "$bin" --quiet hhd $(args_of "$case") --out "$dir" >/dev/null
  python3 - "$label" "$case" "$OUT/time.txt" "$dir/summary.json" <<'EOF'
import json, sys
label, case, tfile, sfile = sys.argv[1:5]
wall, rss_kb, user, sys_ = open(tfile).read().split()[-4:]
j = json.load(open(sfile))
s = j["seconds"]
g = lambda k: s.get(k, 0.0)
stages = g("virtual_nodes") + g("mesh") + g("cell_field") + g("geometry") + g("assembly") + g("rhs") + g("solve") + g("fields")
read = g("compute_total") - stages
out = g("command_total") - g("compute_total")
its = "/".join(str(x["iterations"]) for x in j["solves"])
c = j["counts"]
print(label, case, wall, "%.2f" % (int(rss_kb) / 1e6), c["true_nodes"] + c["virtual_nodes"], c["cells"],
      "%.2f" % read, "%.2f" % g("virtual_nodes"), "%.2f" % (g("mesh") + g("cell_field")),
      "%.2f" % (g("geometry") + g("assembly") + g("rhs")), "%.2f" % g("solve"), "%.2f" % g("fields"), "%.2f" % out, its,
      "%.2f" % (float(user) + float(sys_)))
EOF
}

results="$OUT/results.txt"
: > "$results"
for case in $CASES; do
  n=$RUNS
  [ "$case" = pad1 ] && n=1
  for ((r = 0; r < n; ++r)); do
    one new "$GH" "$case" | tee -a "$results"
    if [ -n "$GH_BASE" ]; then one base "$GH_BASE" "$case" | tee -a "$results"; fi
  done
done

echo
echo "| binary | case | runs | nodes | cells | wall [s] | CPU [s] | peak RSS [GB] | read | padding | mesh | assemble | solve | fields | output | AMG its u/vx/vy/vz |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
python3 - "$results" <<'EOF'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip()]
keys = []
for r in rows:
    if (r[0], r[1]) not in keys: keys.append((r[0], r[1]))
for k in keys:
    rs = [r for r in rows if (r[0], r[1]) == k]
    med = lambda i: "%.2f" % statistics.median(float(r[i]) for r in rs)
    print("| %s | %s | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
        k[0], k[1], len(rs), rs[0][4], rs[0][5], med(2), med(14), med(3), med(6), med(7), med(8), med(9), med(10), med(11), med(12), rs[-1][13]))
EOF
