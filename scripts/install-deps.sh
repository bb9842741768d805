#!/usr/bin/env bash
# Installs every Debian package softbench needs to build, test and plot.
# Idempotent and quiet: runs `apt-get update` once, and only when something is missing.
# Usage (as root): scripts/install-deps.sh [--tests]
#   --tests  also what only the test suite needs (fuzzing toolchain, chromium, Slurm); the main
#            job builds and runs the CLI and skips them.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git
  libbullet-dev                        # Bullet 3.24, incl. the float64 (double precision) build
  libeigen3-dev
  libpcl-dev                           # PCD files (recordings: bench/src/pcd_io.cpp); bookworm has no smaller PCL -dev
  libsuitesparse-dev
  libosmesa6-dev
  catch2
  libnanoflann-dev
  libyaml-cpp-dev
  libcli11-dev
  nlohmann-json3-dev
  libfmt-dev
  libstb-dev
  python3-matplotlib
  pybind11-dev python3-pybind11 python3-dev python3-numpy   # the Python API (python/): module + embedded controllers
)
if [ "${1:-}" = "--tests" ]; then
  PACKAGES+=(
    clang-14 libclang-rt-14-dev        # libFuzzer + ASan/UBSan runtimes: scripts/test.sh runs fuzz/ (scripts/fuzz.sh)
    chromium                           # headless check of report.html (ctest bench_report_browser)
    slurm-wlm munge                    # private single-node Slurm (scripts/slurm-smoke.sh, ctest bench_slurm_smoke)
  )
elif [ -n "${1:-}" ]; then
  echo "install-deps: unknown argument '$1' (expected --tests or nothing)" >&2
  exit 2
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${#missing[@]} missing packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
