#!/usr/bin/env bash
# The README's test command: installs what is missing, builds, fuzzes the input parsers for a
# bounded time, runs every test with ctest.
# Usage (as root on Debian bookworm): bash scripts/test.sh   [ctest args, e.g. -L quick]
#   SOFTBENCH_FUZZ_SECONDS=N  seconds per fuzz target (3 targets; default 20 = 60 s in all;
#                             0 skips the fuzz build and run)
# Exit status: non-zero when the build, the fuzz run (crash, hang, sanitizer report) or any
# test fails. The fuzz run comes first so that ctest's summary closes the output.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
fuzz_status=0
fuzz_seconds=${SOFTBENCH_FUZZ_SECONDS:-20}
if [ "$fuzz_seconds" != 0 ]; then
  t0=$(date +%s)
  bash scripts/fuzz.sh "$fuzz_seconds" || fuzz_status=$?
  echo "test.sh: fuzz build + run took $(( $(date +%s) - t0 )) s, status $fuzz_status"
fi
# Pinned for bit-stable, fast software rendering on 2 cores (notes: render-pcl-solvers.md §1.6).
export GALLIUM_DRIVER=llvmpipe LP_NUM_THREADS=0
cd build
test_status=0
ctest --output-on-failure -j"$(nproc 2>/dev/null || echo 2)" "$@" || test_status=$?
if [ $fuzz_status -ne 0 ]; then
  echo "test.sh: FUZZ FAILED (crash, hang or sanitizer report: see build-fuzz/*.log, build-fuzz/artifacts/)" >&2
  exit $fuzz_status
fi
exit $test_status
