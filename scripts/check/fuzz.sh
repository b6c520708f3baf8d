#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Runs every libFuzzer target in fuzz/ for FUZZ_SECONDS each, one after the
# other (the machine's cores are shared), and writes executions, coverage and
# findings to docs/fuzzing.md.
#
#   FUZZ_SECONDS=600 bash scripts/check/fuzz.sh          # the bench run (>= 10 min per target)
#   bash scripts/check/fuzz.sh --ci                      # CI: stored corpus, seed 1, 20000/6000 runs, fails on a finding
#
# Environment: FUZZ_SECONDS (default 600), FUZZ_BUILD (default build-fuzz),
# FUZZ_WORK (default /tmp/meshsimp-fuzz: working corpora, logs, artifacts),
# FUZZ_TARGETS (default: all *_fuzzer targets), FUZZ_DOC (default docs/fuzzing.md).
# The build is clang 14 with -fsanitize=fuzzer,address,undefined
# (scripts/install-fuzz-deps.sh installs it). Only our code is instrumented:
# OpenMesh, Embree and TBB are the system's libraries, so "coverage" counts
# edges in meshsimp's library and the target.
set -euo pipefail
cd "$(dirname "$0")/../.."
ci=0
[ "${1:-}" = "--ci" ] && ci=1
seconds=${FUZZ_SECONDS:-600}
build=${FUZZ_BUILD:-build-fuzz}
work=${FUZZ_WORK:-/tmp/meshsimp-fuzz}
# CI starts from the stored seeds only: a working corpus left by earlier runs
# on the same machine would make the run explore other inputs than this
# command does elsewhere (a CI failure must reproduce from the clone alone).
[ "$ci" = 1 ] && [ -z "${FUZZ_WORK:-}" ] && rm -rf "$work"
doc=${FUZZ_DOC:-docs/fuzzing.md}
targets=${FUZZ_TARGETS:-$(cd fuzz && ls *_fuzzer.cpp | sed 's/\.cpp$//')}

if [ ! -x "$build/read_mesh_fuzzer" ] || [ "${FUZZ_REBUILD:-1}" = 1 ]; then
  cmake -S . -B "$build" -DMESHSIMP_FUZZ=ON -DMESHSIMP_BUILD_TESTS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 >/dev/null
  cmake --build "$build" -j2 --target $targets >/dev/null
fi

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/fuzz/lsan.supp:print_suppressions=0}
rows=()
findings_total=0
for t in $targets; do
  dir="$work/$t"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  seeds=("fuzz/corpus/$t")
  [ "$t" = read_mesh_fuzzer ] && seeds+=("tests/data/hostile")
  [ "$t" = ply_decoder_fuzzer ] && seeds+=("tests/data/hostile")
  before=$(ls "$dir/artifacts" | wc -l)
  log="$dir/run.log"
  # -malloc_limit_mb: a 4 KB input must never make the reader allocate 256 MB
  # (allocation driven by a header's claim); -timeout: no input may take 10 s.
  start=$(date +%s)
  set +e
  # CI uses a fixed seed and a fixed number of runs (about 30 s each on the
  # 2-core machine) instead of a time limit: the same binary then explores the
  # same inputs on any machine, so a CI failure is a change in our code, not
  # a faster machine reaching further, and it reproduces with this command.
  seed_flag=()
  if [ "$ci" = 1 ]; then
    runs=20000
    [ "$t" = simplify_fuzzer ] && runs=6000
    seed_flag=(-seed=1 -runs="${FUZZ_CI_RUNS:-$runs}")
  fi
  "$build/$t" "$dir/corpus" "${seeds[@]}" "${seed_flag[@]}" -max_total_time="$seconds" -max_len=4096 -timeout=10 \
    -rss_limit_mb=2048 -malloc_limit_mb=256 -print_final_stats=1 -artifact_prefix="$dir/artifacts/" \
    >"$log" 2>&1
  rc=$?
  set -e
  elapsed=$(( $(date +%s) - start ))
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | awk '{print $2}' | tail -1)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | awk '{print $2}' | tail -1)
  rss=$(grep -o 'stat::peak_rss_mb: *[0-9]*' "$log" | awk '{print $2}' | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(echo "$last" | grep -o 'cov: [0-9]*' | awk '{print $2}')
  ft=$(echo "$last" | grep -o 'ft: [0-9]*' | awk '{print $2}')
  corp=$(ls "$dir/corpus" | wc -l)
  after=$(ls "$dir/artifacts" | wc -l)
  new=$(( after - before ))
  findings_total=$(( findings_total + new ))
  found="none"
  if [ "$new" -gt 0 ] || [ "$rc" -ne 0 ]; then
    found="$(ls -t "$dir/artifacts" | head -"$(( new > 0 ? new : 1 ))" | tr '\n' ' ')(exit $rc; log $log)"
  fi
  echo "$t: ${elapsed}s, ${execs:-?} executions (${rate:-?}/s), cov ${cov:-?}, ft ${ft:-?}, corpus $corp, peak RSS ${rss:-?} MB, findings: $found" >&2
  rows+=("| \`$t\` | $elapsed | ${execs:-?} | ${rate:-?} | ${cov:-?} | ${ft:-?} | $corp | ${rss:-?} | $found |")
done

if [ "$ci" = 1 ]; then
  [ "$findings_total" -eq 0 ] || { echo "fuzz: $findings_total finding(s); see $work/*/artifacts" >&2; exit 1; }
  exit 0
fi

{
  echo "# Fuzzing results"
  echo
  echo "Written by \`scripts/check/fuzz.sh\` (FUZZ_SECONDS=$seconds) on $(date -u +%Y-%m-%d) at commit"
  echo "\`$(git rev-parse --short HEAD)\`$(git diff --quiet HEAD -- fuzz mesh local_simplify distance || echo ' (with local changes)'),"
  echo "$(nproc) cores shared with other work. clang 14, \`-fsanitize=fuzzer,address,undefined\`;"
  echo "coverage (\`cov\`: edges, \`ft\`: features) counts meshsimp's own code only (OpenMesh,"
  echo "Embree and TBB are uninstrumented system libraries). Inputs up to 4096 bytes;"
  echo "an input taking over 10 s or allocating over 256 MB at once is a finding."
  echo "How the targets work and what they check: [robustness.md](robustness.md#fuzzing)."
  echo
  echo "| target | seconds | executions | exec/s | cov | ft | corpus | peak RSS MB | findings |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
  printf '%s\n' "${rows[@]}"
} >"$doc"
echo "wrote $doc" >&2
