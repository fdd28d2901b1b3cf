#!/usr/bin/env bash
# `mpiexec -n N grainhodge run` (issue 21): a plane strain compression test split into N domains,
# one per rank, writes the same time series and snapshots, byte for byte, as the same test run in
# one process without mpiexec. Launched by ctest (tests/CMakeLists.txt) as
#   run_on_ranks.sh GRAINHODGE MPIEXEC WORKDIR BOUNDARY reference
#   run_on_ranks.sh GRAINHODGE MPIEXEC WORKDIR BOUNDARY ranks N
#   run_on_ranks.sh GRAINHODGE MPIEXEC WORKDIR BOUNDARY resume N M
#   run_on_ranks.sh GRAINHODGE MPIEXEC WORKDIR BOUNDARY refusals
#   run_on_ranks.sh GRAINHODGE MPIEXEC WORKDIR membrane planar N
#   run_on_ranks.sh GRAINHODGE MPIEXEC WORKDIR BOUNDARY energy N
#   run_on_ranks.sh GRAINHODGE MPIEXEC WORKDIR membrane guided|triaxial N
#   run_on_ranks.sh GRAINHODGE MPIEXEC WORKDIR plane|grains passive N
# BOUNDARY: membrane or servo_walls. `reference` runs the test in one process (a ctest fixture the
# others need); `ranks N` runs it on N ranks and compares; `resume N M` stops a longer run on N
# ranks with SIGTERM during consolidation, resumes it on M ranks, stops it again during shearing,
# resumes it on N and compares the finished run with the longer run in one process; `refusals`:
# what does not run on ranks (commands other than run, specimen, bench) is refused, said once;
# `planar N`: the 2D plane strain example's first 2 %, in one process and on N ranks; `energy N`:
# the test with output.energy_balance = true (the work and dissipation columns) in one process and
# on N ranks; `guided N`, `triaxial N`: the membrane with guided loose grains, and the triaxial
# test behind it, in one process and on N ranks; `passive N` (BOUNDARY plane or grains): the 2D
# passive wall test in one process, on N ranks, and stopped on N ranks and resumed on 2.
# The specimen: a 2.25 x 4 x 1.2 cm cut of tests/data/packing_10k.csv, sheared to eps1 = 1.5 %
# with snapshots whose increment windows start before the run's middle, one of them at eps1 = 0.
set -euo pipefail
gh=$1 mpiexec=$2 work=$3 boundary=$4 mode=$5
src=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$work"
scenario=$work/$boundary.toml
reference=$work/reference_$boundary
# Written by every test (the same text), renamed into place: tests running side by side never read
# a half-written file.
cat > "$scenario.$$" <<EOF
[specimen]
packing = "$src/tests/data/packing_10k.csv"
sub_box = [0.0, 0.0, 0.0, 0.0225, 0.04, 0.012]
[test]
type = "plane_strain"
lateral_boundary = "$boundary"
strain_rate = 20.0
final_strain = 0.015
[consolidation]
frictionless = false
stress_tolerance = 0.05
unbalanced = 0.05
[output]
interval_strain = 0.0005
snapshot_strains = [0.0, 0.004, 0.015]  # 0.004: its window starts at eps1 = 0, after the first snapshot
snapshot_interval = 0.0
increment_window = 0.004
increment_steps = [1, 50]
checkpoint_steps = 100
EOF
mv "$scenario.$$" "$scenario"

mpirun() { "$mpiexec" --oversubscribe -n "$1" "$gh" --quiet --threads 1 "${@:2}"; }

# Every file a run writes that is not a timing or a log: the time series, the snapshots' CSVs.
compare() {
  local a=$1 b=$2 n=0
  cmp "$a/timeseries.csv" "$b/timeseries.csv"
  for f in "$a"/snapshots/*.csv; do
    cmp "$f" "$b/snapshots/$(basename "$f")"
    n=$((n + 1))
  done
  [ "$n" -ge 3 ] || { echo "only $n snapshots in $a" >&2; exit 1; }
  [ "$(ls "$a"/snapshots/*.csv | wc -l)" = "$(ls "$b"/snapshots/*.csv | wc -l)" ]
  grep -q '"mpi_ranks"' "$b/summary.json"
  echo "$b: the same time series and $n snapshots as the run in one process"
}

# SIGTERM to the ranks of the run into $1 (command lines starting with grainhodge's, not
# mpiexec's), found in /proc: no procps needed.
signal_ranks() {
  local f cmd
  for f in /proc/[0-9]*/cmdline; do
    cmd=$(tr '\0' ' ' < "$f" 2> /dev/null) || continue
    case "$cmd" in
      "$gh --quiet --threads 1 run "*" $1 "*) kill -TERM "$(basename "$(dirname "$f")")" 2> /dev/null || true ;;
    esac
  done
}

# Starts (with a scenario) or has started (without: a resume running in the background) a run on
# $1 ranks into $3, and sends SIGTERM to its ranks (not to mpiexec) after a checkpoint written
# during consolidation (the second one this loop sees), during shearing (one after eps1 = 0's) or
# while pushing (passive: one after u = 0's), then checks that it stopped with its checkpoint and
# without a summary.
stop_after_a_checkpoint() {
  local ranks=$1 scen=$2 out=$3 stage=$4 first="" inode launcher after=""
  case "$stage" in
    shearing) after="consolidation (with friction): done" ;;
    pushing) after="^push:" ;;
  esac
  if [ -n "$scen" ]; then
    mpirun "$ranks" run "$scen" --out "$out" &
  fi
  launcher=$!
  for _ in $(seq 1 6000); do
    if [ -z "$after" ] || grep -q "$after" "$out/run.log" 2>/dev/null; then
      inode=$(stat -c %i "$out/checkpoint.bin" 2>/dev/null || true)
      if [ -n "$inode" ]; then
        if [ -z "$first" ]; then first=$inode; elif [ "$inode" != "$first" ]; then break; fi
      fi
    fi
    sleep 0.02
  done
  signal_ranks "$out"
  if wait "$launcher"; then
    echo "the $ranks-rank run was not stopped ($stage)" >&2
    exit 1
  fi
  [ -f "$out/checkpoint.bin" ] && [ ! -f "$out/summary.json" ]
}

case "$mode" in
  reference)
    rm -rf "$reference"
    "$gh" --quiet --threads 1 run "$scenario" --out "$reference"
    ;;
  ranks)
    n=$6 out=$work/${boundary}_$6_ranks
    rm -rf "$out"
    mpirun "$n" run "$scenario" --out "$out"
    compare "$reference" "$out"
    ;;
  resume)
    # A longer run (eps1 = 3 %), so that the second stop falls well inside the shearing.
    n=$6 m=$7 out=$work/${boundary}_resume_$6_to_$7
    long=$work/${boundary}_long.toml
    sed 's/^final_strain = .*/final_strain = 0.03/' "$scenario" > "$long.$$" && mv "$long.$$" "$long"
    rm -rf "$out" "$work/reference_long_$boundary"
    "$gh" --quiet --threads 1 run "$long" --out "$work/reference_long_$boundary"
    # Stopped by SIGTERM on N ranks during consolidation, resumed on M; stopped again on M ranks
    # during shearing, resumed on N.
    stop_after_a_checkpoint "$n" "$long" "$out" consolidation
    mpirun "$m" run --resume "$out" &
    stop_after_a_checkpoint "$m" "" "$out" shearing
    mpirun "$n" run --resume "$out"
    compare "$work/reference_long_$boundary" "$out"
    ;;
  planar)
    # 2D: the README's layer (examples/specimen_2d.toml, 1 539 discs) to eps1 = 2 % behind the
    # membrane, with the contacts' snapshots; in one process and on N ranks.
    n=$6 dir=$work/planar
    rm -rf "$dir"
    mkdir -p "$dir"
    "$gh" --quiet --threads 1 specimen "$src/examples/specimen_2d.toml" --out "$dir/specimen"
    sed "s/^final_strain = .*/final_strain = 0.02/; s|^packing = .*|packing = \"$dir/specimen/specimen.csv\"|" \
      "$src/examples/plane_strain_2d.toml" > "$dir/test.toml"
    "$gh" --quiet --threads 1 run "$dir/test.toml" --out "$dir/one"
    mpirun "$n" run "$dir/test.toml" --out "$dir/ranks"
    compare "$dir/one" "$dir/ranks"
    ls "$dir"/ranks/snapshots/contacts_*.csv > /dev/null
    ;;
  energy)
    # The energy bookkeeping's sums are exact (core/exact_sum.hpp): the same bits on any rank count.
    n=$6 dir=$work/energy_$boundary
    rm -rf "$dir"
    mkdir -p "$dir"
    sed 's/^\[output\]$/[output]\nenergy_balance = true/' "$scenario" > "$dir/energy.toml"
    "$gh" --quiet --threads 1 run "$dir/energy.toml" --out "$dir/one"
    mpirun "$n" run "$dir/energy.toml" --out "$dir/ranks"
    head -1 "$dir/ranks/timeseries.csv" | grep -q "friction_dissipation.*energy_balance_error"
    compare "$dir/one" "$dir/ranks"
    echo "the energy columns on $n ranks: the one-process run's bytes"
    ;;
  guided|triaxial)
    # The membrane's other cases on N ranks, each rank rasterizing its own grains: guided loose
    # grains (the second hits combined over the ranks too), and the triaxial test (four membrane
    # faces whose grids wrap round the vertical edges).
    n=$6 dir=$work/$mode
    rm -rf "$dir"
    mkdir -p "$dir"
    case "$mode" in
      guided) sed 's/^\[consolidation\]$/[membrane]\nloose_grains = "guided"\n[consolidation]/' "$scenario" > "$dir/test.toml" ;;
      # A square section: the plane strain cut is five grains deep.
      triaxial) sed 's/^type = "plane_strain"$/type = "triaxial"/; s/^sub_box = .*/sub_box = [0.0, 0.0, 0.0, 0.0225, 0.04, 0.0225]/' "$scenario" > "$dir/test.toml" ;;
    esac
    grep -q 'loose_grains = "guided"\|type = "triaxial"' "$dir/test.toml"
    "$gh" --quiet --threads 1 run "$dir/test.toml" --out "$dir/one"
    mpirun "$n" run "$dir/test.toml" --out "$dir/ranks"
    compare "$dir/one" "$dir/ranks"
    ;;
  passive)
    # The 2D passive wall test (a frictionless plane, or a column of driven grains: BOUNDARY is
    # plane or grains) on a small layer (about 300 discs, 0.8-1.6 mm, 4 x 1.5 cm), unloaded,
    # settled and pushed to u/H = 1 %: in one process and on N ranks; then stopped by SIGTERM on N
    # ranks while pushing and resumed on 2, equal to the one-process run.
    wall=$4 n=$6 dir=$work/passive_$4_$6
    rm -rf "$dir"
    mkdir -p "$dir"
    cat > "$dir/layer.toml" <<EOT
dimension = 2
e0 = 0.22
confining_stress = 200e3
seed = 3
[box]
width_x = 0.04
height_y = 0.015
depth_z = 0.001
[grading]
d_min = 0.8e-3
d_max = 1.6e-3
EOT
    "$gh" --quiet --threads 1 specimen "$dir/layer.toml" --out "$dir/layer"
    cat > "$dir/test.toml" <<EOT
[specimen]
packing = "$dir/layer/specimen.csv"
[test]
type = "passive_wall"
wall = "$wall"
gravity = 981.0
final_displacement = 0.01
[preparation]
unload_steps = 1000
[output]
interval = 0.002
snapshots = [0.0, 0.005, 0.01]
increment_window = 0.004
increment_steps = [1, 10]
checkpoint_steps = 200
contacts = true
EOT
    "$gh" --quiet --threads 1 run "$dir/test.toml" --out "$dir/one"
    mpirun "$n" run "$dir/test.toml" --out "$dir/ranks"
    compare "$dir/one" "$dir/ranks"
    ls "$dir"/ranks/snapshots/contacts_u_*.csv > /dev/null
    # Stopped while pushing (a checkpoint after u = 0's) on N ranks, resumed on 2.
    stop_after_a_checkpoint "$n" "$dir/test.toml" "$dir/resumed" pushing
    mpirun 2 run --resume "$dir/resumed"
    compare "$dir/one" "$dir/resumed"
    ;;
  refusals)
    # What does not run on ranks yet is refused before anything is written, by rank 0 alone.
    out=$work/${boundary}_refused
    rm -rf "$out"
    if mpirun 2 hhd --input "$src/tests/data/packing_10k.csv" --out "$out" 2> "$work/refused.txt"; then exit 1; fi
    grep -q "'grainhodge hhd' runs in one process, not on 2 MPI ranks" "$work/refused.txt"
    [ "$(grep -c "runs in one process" "$work/refused.txt")" = 1 ]
    [ ! -e "$out" ]
    echo "refused, naming why, with nothing written"
    ;;
  *)
    echo "run_on_ranks.sh: unknown mode $mode" >&2
    exit 2
    ;;
esac
