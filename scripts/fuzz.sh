#!/usr/bin/env bash
# libFuzzer on the scene loader (fuzz/), one command:
#   scripts/fuzz.sh [SECONDS] [libFuzzer flags...]
# Builds build-fuzz/fuzz_scene_loader with clang, ASan and UBSan, then fuzzes for SECONDS
# (default 600) from the seed corpus fuzz/corpus/ and scenes/; new inputs go to
# build-fuzz/corpus/, crashes to build-fuzz/crash-*. Needs clang (Debian: apt-get install clang).
set -euo pipefail
POSH_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${POSH_BUILD:-$POSH_ROOT/build-fuzz}"
seconds="${1:-600}"
if [ $# -gt 0 ]; then shift; fi
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S "$POSH_ROOT" -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release \
  -DPOSH_BUILD_FUZZ=ON -DPOSH_SANITIZE=address,undefined -DPOSH_BUILD_TESTS=OFF \
  -DPOSH_BUILD_BENCHMARKS=OFF "${launcher[@]}" >/dev/null
cmake --build "$build" -j "${POSH_JOBS:-2}" --target fuzz_scene_loader
mkdir -p "$build/corpus"
cd "$build"
# 4 KiB inputs at most (every committed scene fits; on the shared 2-core machine 64 KiB inputs ran
# at about 130 exec/s, 4 KiB ones at about 250), 2 GiB of memory, 10 s per input: a slower input
# is a hang. Later flags in "$@" override these.
status=0
ASAN_OPTIONS="detect_leaks=1 ${ASAN_OPTIONS:-}" \
  ./fuzz/fuzz_scene_loader -max_total_time="$seconds" -max_len=4096 -rss_limit_mb=2048 -timeout=10 \
  -print_final_stats=1 "$@" corpus "$POSH_ROOT/fuzz/corpus" "$POSH_ROOT/scenes" 2>&1 |
  tee fuzz.log || status=$?
echo "fuzz summary: $(grep -E '^stat::number_of_executed_units' fuzz.log | awk '{print $2}') executions" \
  "in $(grep -E '^stat::(average_exec_per_sec)' fuzz.log | awk '{print $2}') exec/s;" \
  "crash/leak/timeout files: $(ls crash-* leak-* timeout-* oom-* 2>/dev/null | wc -l); exit $status"
exit "$status"
