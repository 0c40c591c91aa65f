#!/usr/bin/env bash
# tools/test.sh — install what is missing, build Release, run the whole test
# suite with CTest: unit, kernel (OpenCL under PoCL) and mpi (under mpirun)
# labels.  Slow tests (label slow) only with --slow.  .ci/run calls this.
#   tools/test.sh [--slow] [extra ctest arguments]
set -euo pipefail
. "$(dirname "$0")/setup.sh"

ctest_args=(-LE slow)
if [[ "${1:-}" == "--slow" ]]; then
  ctest_args=()
  shift
fi

pray_install_packages
pray_build -DPRAY_WERROR=ON
cd "$PRAY_BUILD_DIR"
ctest --output-on-failure --timeout 600 -j "$(nproc 2>/dev/null || echo 2)" "${ctest_args[@]}" "$@"
