#!/usr/bin/env bash
# Configures and builds softbench in Release (-O2, no -g) into build/.
# Usage: scripts/build.sh [extra cmake args...]
# SOFTBENCH_TARGETS="softbench ..." builds only those targets (the main job needs only the CLI,
# which skips the ~100 test and fuzz translation units); default: everything.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
targets=()
for t in ${SOFTBENCH_TARGETS:-}; do targets+=(--target "$t"); done
cmake --build build -j"$jobs" "${targets[@]}"
