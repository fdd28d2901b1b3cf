#!/usr/bin/env bash
# `mpiexec -n N grainhodge specimen` (issue 21): the compaction split into N domains, one per rank,
# writes the same packing, byte for byte, as the generation in one process without mpiexec.
# Launched by ctest (tests/CMakeLists.txt) as
#   specimen_on_ranks.sh GRAINHODGE MPIEXEC WORKDIR CONFIG reference
#   specimen_on_ranks.sh GRAINHODGE MPIEXEC WORKDIR CONFIG ranks N
#   specimen_on_ranks.sh GRAINHODGE MPIEXEC WORKDIR CONFIG failure N
#   specimen_on_ranks.sh GRAINHODGE MPIEXEC WORKDIR CONFIG opened N
# CONFIG: a specimen file (examples/specimen_small.toml: 2 682 spheres, four densification
# stages; examples/specimen_2d.toml: a 2D layer). `reference` generates it in one process (a ctest
# fixture the others need); `ranks N` on N ranks, and compares the packing and every figure of
# specimen.json but the timing and the ranks' own; `failure N`: a generation that fails on N ranks
# (max_steps too small) says so once, exits non-zero and leaves no folder; `opened N`: the
# generation with compaction.opening_strain (the domains built anew after the dilation), in one
# process and on N ranks, compared.
set -euo pipefail
gh=$1 mpiexec=$2 work=$3 config=$4 mode=$5
name=$(basename "$config" .toml)
reference=$work/reference_$name
mkdir -p "$work"
mpirun() { "$mpiexec" --oversubscribe -n "$1" "$gh" --quiet --threads 1 "${@:2}"; }
figures() { grep -v -e '"seconds"' -e '"mpi_ranks"' -e '"domain_rebuilds"' "$1/specimen.json"; }
case $mode in
  reference)
    rm -rf "$reference"
    "$gh" --quiet --threads 1 specimen "$config" --out "$reference"
    ;;
  ranks)
    n=$6 out=$work/${name}_$6_ranks
    rm -rf "$out"
    mpirun "$n" specimen "$config" --out "$out"
    cmp "$reference/specimen.csv" "$out/specimen.csv"
    diff <(figures "$reference") <(figures "$out")
    grep -q "\"mpi_ranks\": $n" "$out/specimen.json"
    echo "$out: the packing of the generation in one process, byte for byte, on $n ranks"
    ;;
  opened)
    n=$6 one=$work/${name}_opened_1 many=$work/${name}_opened_$6_ranks
    rm -rf "$one" "$many"
    ! grep -q '^\[compaction\]' "$config"
    { cat "$config"; printf '\n[compaction]\nopening_strain = 0.005\n'; } > "$work/$name.opened.toml"
    "$gh" --quiet --threads 1 specimen "$work/$name.opened.toml" --out "$one"
    mpirun "$n" specimen "$work/$name.opened.toml" --out "$many"
    grep -q '"dense_coordination_number"' "$one/specimen.json"
    cmp "$one/specimen.csv" "$many/specimen.csv"
    diff <(figures "$one") <(figures "$many")
    echo "$many: the opened packing of one process, byte for byte, on $n ranks"
    ;;
  failure)
    n=$6 out=$work/${name}_failure
    rm -rf "$out"
    ! grep -q '^\[compaction\]' "$config"
    { cat "$config"; printf '\n[compaction]\nmax_steps = 300\n'; } > "$work/$name.failing.toml"
    set +e
    mpirun "$n" specimen "$work/$name.failing.toml" --out "$out" 2> "$work/failure.err"
    rc=$?
    set -e
    cat "$work/failure.err"
    [ "$rc" -ne 0 ] || { echo "a failed generation exited with 0" >&2; exit 1; }
    [ "$(grep -c 'no equilibrium within compaction.max_steps = 300' "$work/failure.err")" = 1 ] || { echo "the failure not said once" >&2; exit 1; }
    [ ! -e "$out" ] || { echo "a failed generation left $out" >&2; exit 1; }
    echo "failure on $n ranks: said once, exit $rc, no folder"
    ;;
  *) echo "unknown mode $mode" >&2; exit 2 ;;
esac
