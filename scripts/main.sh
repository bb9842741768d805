#!/usr/bin/env bash
# The README's main-job command: installs what is missing, builds, runs the default
# benchmark suite and writes results/.
# Usage (as root on Debian bookworm): bash scripts/main.sh [--out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
export GALLIUM_DRIVER=llvmpipe LP_NUM_THREADS=0
out=results/main
if [ "${1:-}" = "--out" ]; then out=$2; fi
mkdir -p "$out"
# The ci suite (every task, shortened; exits 1 when a gate fails). Until the episode runner is
# built (all modules present), the engine's sag study instead.
caps=$(./build/bench/softbench list)
if [[ "$caps" == *"episode runner: built"* ]]; then
  ./build/bench/softbench suite ci --out "$out" --jobs "$(nproc 2>/dev/null || echo 2)"
else
  ./build/bench/softbench demo sag --out "$out"
fi
