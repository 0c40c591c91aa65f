#!/usr/bin/env bash
# tools/setup.sh — shared set-up of tools/demo.sh and tools/test.sh:
# installs missing Debian packages (apt-get only when something is missing),
# exports what OpenCL/MPI need to run as root in CI, and configures + builds
# Release into build/ (or $PRAY_BUILD_DIR).  Source it: `. tools/setup.sh`.
set -euo pipefail

PRAY_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PRAY_BUILD_DIR="${PRAY_BUILD_DIR:-$PRAY_ROOT/build}"
export PRAY_ROOT PRAY_BUILD_DIR

PRAY_PACKAGES=(
  build-essential cmake pkg-config clang clang-format
  libgtest-dev libbenchmark-dev libglm-dev libopenexr-dev libpng-dev
  nlohmann-json3-dev libcli11-dev libexpat1-dev zlib1g-dev libhwy-dev
  ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers pocl-opencl-icd clinfo
  libopenmpi-dev openmpi-bin
  python3 python3-numpy python3-matplotlib
  python3-dev pybind11-dev python3-meshio
)

pray_install_packages() {
  local missing=()
  for p in "${PRAY_PACKAGES[@]}" "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "setup: installing ${missing[*]}"
    local sudo=""
    [[ $(id -u) -ne 0 ]] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
}

# Open MPI refuses root without these (CI runs as root); PoCL caches kernel
# binaries in a writable folder; OpenMPI should not look for InfiniBand.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_btl="^openib" OMPI_MCA_rmaps_base_oversubscribe=1
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PRAY_BUILD_DIR/pocl-cache}"
mkdir -p "$POCL_CACHE_DIR" 2>/dev/null || true
# Tools use Debian's python (matplotlib from apt), not whatever python3 is first on PATH.
export PRAY_PYTHON="${PRAY_PYTHON:-/usr/bin/python3}"

pray_build() {
  local jobs
  jobs="$(nproc 2>/dev/null || echo 2)"
  # The Python package is built for (and tested with) the tools' Python.
  cmake -S "$PRAY_ROOT" -B "$PRAY_BUILD_DIR" -DCMAKE_BUILD_TYPE=Release \
    -DPython_EXECUTABLE="$PRAY_PYTHON" "$@" >/dev/null
  cmake --build "$PRAY_BUILD_DIR" -j "$jobs"
}
