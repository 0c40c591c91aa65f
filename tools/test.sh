#!/usr/bin/env bash
# tools/test.sh — install what is missing, build Release, run the whole test
# suite with CTest: unit, kernel (OpenCL under PoCL) and mpi (under mpirun)
# labels.  Slow tests (label slow) only with --slow.  .ci/run calls this.
#   tools/test.sh [--slow] [extra ctest arguments]
# Sanitizer runs, each in its own build folder (docs/reliability.md):
#   tools/test.sh --sanitize [extra ctest arguments]  ASan + UBSan (build-asan/): unit tests,
#       fuzz_smoke included; PRAY_ASAN_OPENCL=ON adds the kernel tests under PoCL
#       (build-asan-opencl/).
#   tools/test.sh --tsan [extra ctest arguments]      ThreadSanitizer (build-tsan/): unit
#       tests, the cpu backend's threads (determinism tests) included.
# PRAY_JOBS sets the build's parallelism in these modes (default: all cores).
set -euo pipefail

mode=default
case "${1:-}" in
  --sanitize) mode=asan ;;
  --tsan) mode=tsan ;;
esac
if [[ $mode != default ]]; then
  shift
  # With PoCL, ASan gets its own folder: switching OpenCL on or off rebuilds everything.
  suffix=""
  [[ $mode == asan && ${PRAY_ASAN_OPENCL:-OFF} == ON ]] && suffix="-opencl"
  PRAY_BUILD_DIR="$(cd "$(dirname "$0")/.." && pwd)/build-$mode$suffix"
  export PRAY_BUILD_DIR
fi
. "$(dirname "$0")/setup.sh"

ctest_args=(-LE slow)
if [[ "${1:-}" == "--slow" ]]; then
  ctest_args=()
  shift
fi

pray_install_packages

if [[ $mode == default ]]; then
  pray_build -DPRAY_WERROR=ON
  cd "$PRAY_BUILD_DIR"
  ctest --output-on-failure --timeout 600 -j "$(nproc 2>/dev/null || echo 2)" "${ctest_args[@]}" "$@"
  exit
fi

# Sanitizer modes: warnings are the default mode's business (no -Werror), MPI
# is left out (Open MPI is not instrumented), and a sanitizer report fails
# the test it happens in with a distinctive exit code (86: ASan/UBSan/LSan,
# 66: TSan), also inside the pray processes the CLI tests start.
# PRAY_NATIVE=OFF: GCC 12 places 64-byte-aligned locals in ASan's fake stack
# frames (detect_stack_use_after_return) at 32-byte alignment (GCC PR 110027),
# so -march=native's AVX-512 aligned stores fault on CPUs that have it (AMD
# Zen 4/5, Intel Skylake-SP and later); Highway still dispatches the lanes.
flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DPRAY_WERROR=OFF -DPRAY_WITH_MPI=OFF -DPRAY_PYTHON=OFF
       -DPRAY_BUILD_TESTS=ON -DPRAY_NATIVE=OFF)
labels=unit
if [[ $mode == asan ]]; then
  opencl="${PRAY_ASAN_OPENCL:-OFF}"
  flags+=(-DPRAY_SANITIZE=ON -DPRAY_TSAN=OFF -DPRAY_WITH_OPENCL="$opencl")
  [[ $opencl == ON ]] && labels="unit|kernel"
  export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:exitcode=86:strict_string_checks=1:detect_stack_use_after_return=1}"
  export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1:exitcode=86}"
  # Leaks that PoCL and LLVM keep until exit are theirs (tools/lsan.supp).
  export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$PRAY_ROOT/tools/lsan.supp:print_suppressions=0}"
else
  flags+=(-DPRAY_TSAN=ON -DPRAY_SANITIZE=OFF -DPRAY_WITH_OPENCL=OFF)
  export TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=1:exitcode=66:second_deadlock_stack=1}"
fi
start=$SECONDS
cmake -S "$PRAY_ROOT" -B "$PRAY_BUILD_DIR" "${flags[@]}" >/dev/null
cmake --build "$PRAY_BUILD_DIR" -j "${PRAY_JOBS:-$(nproc 2>/dev/null || echo 2)}"
built=$SECONDS
cd "$PRAY_BUILD_DIR"
status=0
ctest --output-on-failure --timeout 900 -j "$(nproc 2>/dev/null || echo 2)" -L "$labels" \
  "${ctest_args[@]}" "$@" || status=$?
echo "test.sh --${mode/asan/sanitize}: build $((built - start)) s, tests $((SECONDS - built)) s"
exit "$status"
