#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with clang in build-fuzz/ and runs each for a bounded time.
# Usage: scripts/fuzz.sh [seconds per target, default 60] [target ...]
#        (targets: fuzz_scenario fuzz_suite fuzz_sweep; default all three)
# Needs clang-14 + libclang-rt-14-dev (scripts/install-deps.sh installs them). scripts/test.sh
# (CI) calls it with 20 s per target: 60 s of fuzzing in all.
# Seeds: the shipped assets/scenarios and assets/suites plus fuzz/seeds/; new inputs go to
# build-fuzz/corpus/<target>/ (kept between runs), crashes to build-fuzz/artifacts/<target>/.
# Exit status: 0 = no crash, hang (-timeout), leak-free OOM (-rss_limit_mb) or sanitizer report.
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
status=0
for t in "${TARGETS[@]}"; do
  case $t in
    fuzz_scenario) seeds=(assets/scenarios fuzz/seeds/scenario) ;;
    fuzz_suite) seeds=(assets/suites fuzz/seeds/suite) ;;
    fuzz_sweep) seeds=(assets/sweeps) ;;
    *) echo "fuzz.sh: unknown target $t" >&2; exit 2 ;;
  esac
  mkdir -p $B/corpus/$t $B/artifacts/$t
  echo "fuzz.sh: $t for ${SECONDS_PER_TARGET} s"
  if ! $B/fuzz/$t -max_total_time="$SECONDS_PER_TARGET" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
       -dict=fuzz/yaml.dict -artifact_prefix=$B/artifacts/$t/ -print_final_stats=1 \
       $B/corpus/$t "${seeds[@]}" 2>$B/$t.log; then
    status=1
    echo "fuzz.sh: $t FAILED (see $B/$t.log and $B/artifacts/$t/)" >&2
    tail -40 $B/$t.log >&2
  fi
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" $B/$t.log | sed "s/^/fuzz.sh: $t /"
done
exit $status
