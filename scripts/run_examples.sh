#!/usr/bin/env bash
# Runs every example in examples/ (and examples/python/, with Debian's python3) as the README does, from the repository's root, each into
# runs/<name> (the scenario files find their specimens there), and prints one line per example:
# exit status, wall time and the result from its summary. Exit 0 only if every example finished.
#
#   scripts/run_examples.sh [--quick] [--threads N] [--force]
#     --quick    leave out the paper's specimen and test (63 628 spheres: about 7 + 19 minutes with
#                two threads on an idle 2-core machine; 32 minutes for the test on one thread) and
#                the large 2D specimen (44 091 spheres, about 25 minutes on one thread) and the
#                2D passive wall tests (the small box about 12 minutes on one thread, the large
#                box's specimen about 20 and its test about 15)
#     --threads  passed to every command (default: the program's default, all cores)
#     --force    overwrite earlier runs/<name> folders (default: a folder that is not empty is refused)
# Environment: G (the grainhodge binary, default build/apps/grainhodge/grainhodge).
set -euo pipefail
cd "$(dirname "$0")/.."
quick=0 force=() threads=()
while [ $# -gt 0 ]; do
  case $1 in
    --quick) quick=1 ;;
    --force) force=(--force) ;;
    --threads) threads=(--threads "$2"); shift ;;
    *) sed -n '2,12p' "$0"; exit 2 ;;
  esac
  shift
done
G=${G:-build/apps/grainhodge/grainhodge}
[ -x "$G" ] || { echo "no grainhodge binary at $G (build first, or set G)"; exit 2; }

failed=0
# example: what it is, its folder under runs/, the command's words
run_one() {
  local kind=$1 toml=$2 out=$3
  local start end rc=0
  start=$(date +%s)
  "$G" --quiet "${threads[@]}" "$kind" "examples/$toml" --out "runs/$out" "${force[@]}" > "runs/$out.log" 2>&1 || rc=$?
  end=$(date +%s)
  local result="see runs/$out.log"
  if [ "$rc" = 0 ]; then
    if [ "$kind" = specimen ]; then
      result=$(/usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print("%d spheres, e0 = %.4f" % (d["spheres"], d["e0"]))' "runs/$out/specimen.json" 2>/dev/null || echo "no specimen.json")
    elif [[ "$toml" == passive_wall_2d*.toml ]]; then
      result=$(/usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print("%d spheres to u/H = %g, K0 %.3f, K_p %.3f at u/H = %.3f" % (d["spheres"], d["final_u_over_h"], d["k0"], d["kp"], d["kp_u_over_h"]))' "runs/$out/summary.json" 2>/dev/null || echo "no summary.json")
    else
      result=$(/usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print("%d spheres to eps1 = %g, peak phi %.2f deg at %.2f %%" % (d["spheres"], d["final_strain"], d["peak_phi_deg"], 100 * d["peak_eps1"]))' "runs/$out/summary.json" 2>/dev/null || echo "no summary.json")
    fi
  else
    failed=1
  fi
  printf '%-28s exit %d  %5d s  %s\n' "$toml" "$rc" "$((end - start))" "$result"
}

# A Python example (examples/python/NAME.py) into runs/python_NAME (always overwritten).
run_python() {
  local name=$1 start end rc=0
  start=$(date +%s)
  /usr/bin/python3 "examples/python/$name.py" "runs/python_$name" > "runs/python_$name.log" 2>&1 || rc=$?
  end=$(date +%s)
  [ "$rc" = 0 ] || failed=1
  printf '%-28s exit %d  %5d s  %s\n' "python/$name.py" "$rc" "$((end - start))" "$(tail -n 1 "runs/python_$name.log")"
}

mkdir -p runs
run_python demo
run_python friction_sweep
run_one specimen specimen_small.toml specimen_small
run_one run plane_strain_small.toml small
run_one run triaxial_small.toml triaxial_small
run_one run plane_strain_servo_10k.toml servo_10k
run_one specimen specimen_2d.toml specimen_2d
run_one run plane_strain_2d.toml plane_strain_2d
if [ "$quick" = 0 ]; then
  run_one specimen specimen_paper.toml specimen_paper
  run_one run plane_strain_paper.toml plane_strain_paper
  run_one specimen specimen_2d_large.toml specimen_2d_large
  run_one specimen specimen_passive_2d.toml specimen_passive_2d
  run_one run passive_wall_2d.toml passive_wall_2d
  run_one specimen specimen_passive_2d_large.toml specimen_passive_2d_large
  run_one run passive_wall_2d_large.toml passive_wall_2d_large
fi
exit "$failed"
