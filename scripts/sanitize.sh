#!/usr/bin/env bash
# Sanitizer runs, one command each (cmake/Sanitizers.cmake):
#   scripts/sanitize.sh [address,undefined]   build-asan/: every target under ASan + UBSan, then
#                                             the whole CTest suite (the consumer test included)
#   scripts/sanitize.sh thread                build-tsan/: every target under TSan, a small
#                                             `posh bench --threads 4` with graph and OMPL
#                                             planners, then the whole CTest suite
# Any finding fails the run (UBSan and TSan halt on the first report). Extra arguments go to
# ctest (both modes). POSH_TSAN_BENCH replaces the bench arguments of the thread mode. POSH_JOBS
# sets the build parallelism (default 2).
set -euo pipefail
POSH_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mode="${1:-address,undefined}"
if [ $# -gt 0 ]; then shift; fi
jobs="${POSH_JOBS:-2}"
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi

case "$mode" in
  thread)
    build="${POSH_BUILD:-$POSH_ROOT/build-tsan}"
    cmake -S "$POSH_ROOT" -B "$build" -DCMAKE_BUILD_TYPE=Release -DPOSH_SANITIZE=thread \
      -DPOSH_BUILD_BENCHMARKS=OFF "${launcher[@]}" >/dev/null
    cmake --build "$build" -j "$jobs"
    # scripts/tsan.supp: reports in uninstrumented OMPL code, each with the reason it is not a race.
    export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$POSH_ROOT/scripts/tsan.supp ${TSAN_OPTIONS:-}"
    # The benchmark with 4 threads: the one place where episodes of several planners run
    # concurrently (the suite's bench test uses 2).
    read -r -a bench_args <<<"${POSH_TSAN_BENCH:---scenes scenes/forest_01.yaml scenes/narrow_passage.yaml --planners POSH,GPMP2,GPMPGraph,ORCA,RRTConnect,RRTstar --runs 2 --threads 4 --budget 0.05 --quiet}"
    status=0
    (cd "$POSH_ROOT" && "$build/posh" bench "${bench_args[@]}") || status=$?
    if [ "$status" -ne 0 ]; then
      echo "sanitize thread: FAILED, posh bench exit $status (a TSan report halts the run; see above)"
      exit "$status"
    fi
    cd "$build"
    ctest --output-on-failure --timeout 1800 -j "$jobs" "$@" || status=$?
    if [ "$status" -eq 0 ]; then echo "sanitize thread: no TSan report (posh bench ${bench_args[*]}; every test passed)"
    else echo "sanitize thread: FAILED (ctest exit $status); failing tests: $build/Testing/Temporary/LastTestsFailed.log"; fi
    exit "$status"
    ;;
  *address*|*undefined*)
    build="${POSH_BUILD:-$POSH_ROOT/build-asan}"
    cmake -S "$POSH_ROOT" -B "$build" -DCMAKE_BUILD_TYPE=Release -DPOSH_SANITIZE="$mode" \
      -DPOSH_BUILD_BENCHMARKS=OFF "${launcher[@]}" >/dev/null
    cmake --build "$build" -j "$jobs"
    cd "$build"
    status=0
    ASAN_OPTIONS="detect_leaks=1 abort_on_error=1 ${ASAN_OPTIONS:-}" \
      UBSAN_OPTIONS="print_stacktrace=1 halt_on_error=1 ${UBSAN_OPTIONS:-}" \
      ctest --output-on-failure --timeout 1800 -j "$jobs" "$@" || status=$?
    if [ "$status" -eq 0 ]; then echo "sanitize $mode: every test passed with no sanitizer report"
    else echo "sanitize $mode: FAILED (ctest exit $status); failing tests: $build/Testing/Temporary/LastTestsFailed.log"; fi
    exit "$status"
    ;;
  *)
    echo "usage: scripts/sanitize.sh [address,undefined | thread] [args...]" >&2
    exit 2
    ;;
esac
