#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# ThreadSanitizer run of the parallel tests: builds meshsimp and the test
# suite with clang 14 -fsanitize=thread in build-tsan/ and runs the tests that
# exercise several threads (thread-count determinism of simplify, measure and
# the CLI, the pipeline's 1-vs-2-thread run), then summarises the reports.
#
#   bash scripts/check/tsan.sh            # build + run; log in $TSAN_WORK/tsan.log
#
# Environment: TSAN_BUILD (default build-tsan), TSAN_WORK (default
# /tmp/meshsimp-tsan), TSAN_FILTER (gtest filter, default below), JOBS (2).
# Caveat: TBB and Embree are uninstrumented system libraries, so TSan cannot
# see the synchronisation inside TBB's scheduler (task spawn/wait) and may
# report races between a task body and the code that waited for it; each
# report's stack says whether it is in our code. See docs/robustness.md.
# exitcode=0: the CLI children the tests start must not exit 66 on a report,
# so the byte-comparison tests still judge their outputs.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${TSAN_BUILD:-build-tsan}
work=${TSAN_WORK:-/tmp/meshsimp-tsan}
jobs=${JOBS:-2}
filter=${TSAN_FILTER:-"Simplify.OutputDoesNotDependOnTheThreadCount:Measure.BitIdenticalForAnyThreadCount:CliSimplify.SameBytesForOneAndTwoThreads:Pipeline.OneAndTwoThreadsGiveTheSameBytes:SurfaceIndex.*"}
mkdir -p "$work"
start=$(date +%s)
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_CXX_FLAGS="-fsanitize=thread -fno-omit-frame-pointer" -DCMAKE_C_FLAGS="-fsanitize=thread" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" >/dev/null
cmake --build "$build" -j"$jobs" >/dev/null
built=$(date +%s)
log="$work/tsan.log"
set +e
TSAN_OPTIONS="exitcode=0:halt_on_error=0:second_deadlock_stack=1:history_size=4:log_path=$work/report" \
  "$build/meshsimp_tests" --gtest_filter="$filter" >"$log" 2>&1
rc=$?
set -e
ran=$(date +%s)
cat "$work"/report.* >>"$log" 2>/dev/null || true
reports=$(cat "$work"/report.* 2>/dev/null | grep -c '^WARNING: ThreadSanitizer' || true)
rm -f "$work"/report.*
echo "tsan: build $((built - start)) s, tests $((ran - built)) s, gtest exit $rc, $reports ThreadSanitizer report(s)" >&2
grep -E '^\[  (PASSED|FAILED) |^\[       OK|^\[  FAILED' "$log" >&2 || true
if [ "$reports" -gt 0 ]; then
  echo "first frames of each report (our code marked with /work):" >&2
  awk '/^WARNING: ThreadSanitizer/{w=$0; n=0; next} w && /^    #[0-9]/ && n<3 {print w " | " $0; n++; if(n==3) w=""}' "$log" |
    sort | uniq -c | sort -rn | head -30 >&2
fi
echo "log: $log" >&2
