#!/usr/bin/env bash
# The README's test command: installs what is missing, builds, fuzzes the input parsers for a
# bounded time, runs every test with ctest.
# Usage (as root on Debian bookworm): bash scripts/test.sh   [ctest args, e.g. -L quick]
#   SOFTBENCH_FUZZ_RUNS=N     inputs per fuzz target (3 targets; default 20000, deterministic:
#                             libFuzzer seed 1 from the shipped seeds, see scripts/fuzz.sh;
#                             0 skips the fuzz build and run)
# Exit status: non-zero when the build, the fuzz run (crash, hang, sanitizer report) or any
# test fails. The fuzz run comes first so that ctest's summary closes the output.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh --tests
bash scripts/build.sh
fuzz_status=0
fuzz_runs=${SOFTBENCH_FUZZ_RUNS:-20000}
if [ "$fuzz_runs" != 0 ]; then
  t0=$(date +%s)
  # 300 s per target only caps a pathologically slow machine (20000 inputs take ~20 s here).
  FUZZ_RUNS=$fuzz_runs bash scripts/fuzz.sh 300 || fuzz_status=$?
  echo "test.sh: fuzz build + run took $(( $(date +%s) - t0 )) s, status $fuzz_status"
fi
# Pinned for bit-stable, fast software rendering on 2 cores (engine/render/README.md).
export GALLIUM_DRIVER=llvmpipe LP_NUM_THREADS=0
cd build
test_status=0
ctest --output-on-failure -j"$(nproc 2>/dev/null || echo 2)" "$@" || test_status=$?
if [ $fuzz_status -ne 0 ]; then
  # Repeated after ctest's output so that the end of the log says what failed.
  cat ../build-fuzz/failures.txt >&2 || true
  echo "test.sh: FUZZ FAILED (crash, hang or sanitizer report: see build-fuzz/*.log, build-fuzz/artifacts/)" >&2
  exit $fuzz_status
fi
exit $test_status
