#!/usr/bin/env bash
# The README's main-job command: installs what is missing, builds the CLI, runs the default
# benchmark suite (`ci`) and writes results/main/ (or --out DIR).
# Usage (as root on Debian bookworm): bash scripts/main.sh [--out DIR]
# Exit status: the suite's (1 when a regression gate fails, after writing every result).
set -euo pipefail
cd "$(dirname "$0")/.."
out=results/main
if [ "${1:-}" = "--out" ]; then out=$2; fi
t0=$SECONDS
bash scripts/install-deps.sh
t1=$SECONDS
SOFTBENCH_TARGETS=softbench bash scripts/build.sh
t2=$SECONDS
export GALLIUM_DRIVER=llvmpipe LP_NUM_THREADS=0
mkdir -p "$out"
rc=0
./build/bench/softbench suite ci --out "$out" --jobs "$(nproc 2>/dev/null || echo 2)" || rc=$?
t3=$SECONDS
echo "main job: install $((t1 - t0)) s, build $((t2 - t1)) s, ci suite $((t3 - t2)) s, total $((t3 - t0)) s;" \
     "results in $out/ (summary.md)"
exit "$rc"
