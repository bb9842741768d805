#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with clang in build-fuzz/ and runs each.
# Usage: scripts/fuzz.sh [seconds per target, default 60] [target ...]
#        (targets: fuzz_scenario fuzz_suite fuzz_sweep; default all three)
#   FUZZ_RUNS=N   deterministic mode (what CI uses): N inputs per target from libFuzzer seed
#                 FUZZ_SEED (default 1), starting from the seeds alone (a fresh corpus in a
#                 temporary folder), so the same commit fuzzes the same inputs on every machine
#                 and a failure reproduces. The seconds argument is then only a safety cap.
#   otherwise     exploratory mode: random libFuzzer seed, for the given seconds, corpus kept in
#                 build-fuzz/corpus/<target>/ between runs.
# Needs clang-14 + libclang-rt-14-dev (scripts/install-deps.sh --tests installs them).
# Seeds: the shipped assets plus fuzz/seeds/<kind>/ (including inputs of bugs fuzzing found:
# they rerun first on every run). Crashes go to build-fuzz/artifacts/<target>/.
# Exit status: 0 = no crash, hang (-timeout), OOM (-rss_limit_mb) or sanitizer report. On a
# failure the last lines of the target's log are also saved to build-fuzz/failures.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-60}
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=(fuzz_scenario fuzz_suite fuzz_sweep)
# clang-14 is what install-deps.sh installs; the unversioned clang only if a machine has it alone.
if command -v clang++-14 >/dev/null; then DEF_CXX=clang++-14 DEF_CC=clang-14; else DEF_CXX=clang++ DEF_CC=clang; fi
CXX=${CXX_FUZZ:-$DEF_CXX}
CC=${CC_FUZZ:-$DEF_CC}
B=build-fuzz
if [ ! -f $B/CMakeCache.txt ]; then
  cmake -S . -B $B -DSOFTBENCH_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_COMPILER="$CXX" -DCMAKE_C_COMPILER="$CC" \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1" >/dev/null
fi
cmake --build $B -j2 --target "${TARGETS[@]}"
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=0
rm -f $B/failures.txt
status=0
for t in "${TARGETS[@]}"; do
  case $t in
    fuzz_scenario) seeds=(assets/scenarios fuzz/seeds/scenario) ;;
    fuzz_suite) seeds=(assets/suites fuzz/seeds/suite) ;;
    fuzz_sweep) seeds=(assets/sweeps fuzz/seeds/sweep) ;;
    *) echo "fuzz.sh: unknown target $t" >&2; exit 2 ;;
  esac
  mkdir -p $B/artifacts/$t
  if [ -n "${FUZZ_RUNS:-}" ]; then
    corpus=$(mktemp -d)
    mode=(-seed="${FUZZ_SEED:-1}" -runs="$FUZZ_RUNS")
    echo "fuzz.sh: $t, $FUZZ_RUNS inputs from seed ${FUZZ_SEED:-1} (cap ${SECONDS_PER_TARGET} s)"
  else
    corpus=$B/corpus/$t
    mkdir -p "$corpus"
    mode=()
    echo "fuzz.sh: $t for ${SECONDS_PER_TARGET} s"
  fi
  if ! $B/fuzz/$t "${mode[@]}" -max_total_time="$SECONDS_PER_TARGET" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
       -dict=fuzz/yaml.dict -artifact_prefix=$B/artifacts/$t/ -print_final_stats=1 \
       "$corpus" "${seeds[@]}" 2>$B/$t.log; then
    status=1
    { echo "fuzz.sh: $t FAILED (log $B/$t.log, input in $B/artifacts/$t/):"; tail -40 $B/$t.log; } | tee -a $B/failures.txt >&2
  fi
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" $B/$t.log | sed "s/^/fuzz.sh: $t /"
  [ -n "${FUZZ_RUNS:-}" ] && rm -rf "$corpus"
done
exit $status
