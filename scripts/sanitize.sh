#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (issue 8).
#
#   bash scripts/sanitize.sh            # configure + build build-asan, run the whole suite in it
#   JOBS=1 bash scripts/sanitize.sh     # on a machine shared with other work
#   bash scripts/sanitize.sh -L core    # further arguments go to ctest (here: one stage only)
#
# Build type RelWithDebInfo with the flags overridden to "-O1 -g": -O1 keeps the DEM and HHD tests
# fast enough under ASan (Debug's -O0 Eigen is several times slower), -g gives file:line in
# reports, and leaving out -DNDEBUG keeps assert() and Eigen's index checks on, which catch what
# ASan cannot (an out-of-range index that still lands inside an allocation).
#
# Any sanitizer report fails the test that triggered it (halt_on_error / abort_on_error), so a
# clean exit means a clean run. Leak reports from the MPI library that hypre needs are suppressed
# (scripts/lsan.supp, each entry explained there); our own leaks are not. The suppression needs
# full allocation stacks (fast_unwind_on_malloc=0), which makes allocation-heavy tests about twice
# as slow; the whole suite takes hours on 2 shared cores (docs/reliability.md), so on such a machine
# run a stage at a time, e.g. `-L core`, `-L hhd`.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${JOBS:-$(nproc)}"
build="${BUILD_DIR:-build-asan}"

cmake -S . -B "$build" -G Ninja -DGH_SANITIZE=ON -DGH_BUILD_BENCH=OFF -DGH_TEST_TIMEOUT_SCALE=20 \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g"
cmake --build "$build" -j"$jobs"

export ASAN_OPTIONS="detect_leaks=1:fast_unwind_on_malloc=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0"
start=$(date +%s)
ctest --test-dir "$build" --output-on-failure -j"$jobs" "$@"
echo "sanitize.sh: suite clean under ASan+UBSan in $(( $(date +%s) - start )) s"
