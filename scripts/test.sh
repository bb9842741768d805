#!/usr/bin/env bash
# The README's test command: installs what is missing, builds, runs every test with ctest.
# Usage (as root on Debian bookworm): bash scripts/test.sh   [ctest args, e.g. -L quick]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
# Pinned for bit-stable, fast software rendering on 2 cores (notes: render-pcl-solvers.md §1.6).
export GALLIUM_DRIVER=llvmpipe LP_NUM_THREADS=0
cd build
ctest --output-on-failure -j"$(nproc 2>/dev/null || echo 2)" "$@"
