#!/usr/bin/env bash
# Fuzzes every parser of outside input with libFuzzer (docs/testing.md#reliability): builds the
# harnesses of tests/fuzz with clang and -fsanitize=fuzzer,address,undefined, then runs each for
# SECONDS (default 20) from its seed corpus, tests/fuzz/corpus/<harness>/. Prints one line per
# harness with the inputs it ran; exits 1 on the first crash, leak or sanitizer report, leaving
# the input that caused it in the build folder (crash-*, leak-*, oom-*, timeout-*): add it to
# tests/fuzz/regressions/<harness>/ with the fix, and the suite replays it from then on.
#
# Usage: tools/fuzz.sh [SECONDS] [HARNESS...]   (harnesses: config geometry checkpoint capture cli)
# Environment: RAMPMERGE_FUZZ_BUILD (default build-fuzz), RAMPMERGE_FUZZ_JOBS (build jobs, 2),
# RAMPMERGE_FUZZ_RUNS (stop a harness after this many inputs, if sooner than SECONDS; default none).
# Needs clang-14 and libclang-rt-14-dev (tools/install.sh --with-fuzz installs them).
set -euo pipefail
case "${1:-}" in
  -h|--help) sed -n '2,/^set /p' "$0" | sed -n 's/^# \{0,1\}//p'; exit 0 ;;
esac
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=${1:-20}
shift || true
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=(config geometry checkpoint capture cli)
case "$seconds" in ''|*[!0-9]*) echo "fuzz.sh: SECONDS must be a whole number, not '$seconds'" >&2; exit 2 ;; esac
runs=${RAMPMERGE_FUZZ_RUNS:--1}
case "$runs" in -1) ;; ''|*[!0-9]*) echo "fuzz.sh: RAMPMERGE_FUZZ_RUNS must be a whole number, not '$runs'" >&2; exit 2 ;; esac
for h in "${harnesses[@]}"; do
  [ -d "$here/tests/fuzz/corpus/$h" ] || { echo "fuzz.sh: no harness '$h' (no tests/fuzz/corpus/$h)" >&2; exit 2; }
done
command -v clang++-14 >/dev/null || { echo "fuzz.sh: clang++-14 is missing: run tools/install.sh --with-fuzz" >&2; exit 1; }

build=$(realpath -m "${RAMPMERGE_FUZZ_BUILD:-$here/build-fuzz}")
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DRAMPMERGE_FUZZ=ON -DRAMPMERGE_SANITIZE=address,undefined -DRAMPMERGE_NATIVE=OFF \
  -DRAMPMERGE_WERROR=OFF -DRAMPMERGE_BUILD_PYTHON=OFF >/dev/null
targets=()
for h in "${harnesses[@]}"; do targets+=(--target "fuzz_$h"); done
cmake --build "$build" -j "${RAMPMERGE_FUZZ_JOBS:-2}" "${targets[@]}" >/dev/null

# leaks inside libsumo's and spdlog's process-wide singletons are not the parsers'
# a corrupt size may ask for more memory than there is: the reader must refuse it (bad_alloc)
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$here/tests/fuzz/lsan.supp:print_suppressions=0}
status=0
for h in "${harnesses[@]}"; do
  work="$build/fuzz-work/$h"
  rm -rf "$work" && mkdir -p "$work/corpus"
  log="$work/fuzz.log"
  # a fresh corpus each run, seeded from the committed one; artifacts land in $work
  start=$(date +%s)
  set +e
  (cd "$work" && "$build/tests/fuzz/fuzz_$h" -max_total_time="$seconds" -runs="$runs" -rss_limit_mb=2048 \
     -malloc_limit_mb=1024 -timeout=10 -print_final_stats=1 -artifact_prefix="$work/" \
     corpus "$here/tests/fuzz/corpus/$h") >"$log" 2>&1
  rc=$?
  set -e
  ran=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  took=$(($(date +%s) - start))
  if [ "$rc" = 0 ]; then
    echo "fuzz $h: ${ran:-?} inputs in ${took} s, no crash, leak or sanitizer report"
  else
    echo "fuzz $h: FAILED after ${ran:-?} inputs (exit $rc); input and log in $work/" >&2
    grep -E "ERROR|SUMMARY|==[0-9]+==|runtime error|Test unit written" "$log" | head -20 >&2
    status=1
  fi
done
exit $status
