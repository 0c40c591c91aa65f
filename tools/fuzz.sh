#!/usr/bin/env bash
# tools/fuzz.sh — builds the libFuzzer targets (clang, ASan + UBSan, into
# build-fuzz/) and runs each for a bounded time from its seed corpus
# (fuzz/corpus/<target>/), one after the other.  New corpus entries, crash
# inputs and logs go to out/fuzz/<target>/, never into the repository.
# Prints executions and crashes per target; exits 1 if any target crashed.
#   tools/fuzz.sh [seconds-per-target (default 60)] [target ...]
# Replay a crash: build-fuzz/fuzz/fuzz_<target> out/fuzz/<target>/crash-<hash>
set -euo pipefail
. "$(dirname "$0")/setup.sh"

seconds="${1:-60}"
shift || true
targets=("$@")
((${#targets[@]})) || targets=(off vtk vtu tetgen mesh tf image spans messages)
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "fuzz.sh: seconds must be a number, not '$seconds'" >&2; exit 2; }

pray_install_packages libclang-rt-14-dev
build="$PRAY_ROOT/build-fuzz"
cmake -S "$PRAY_ROOT" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DPRAY_FUZZ=ON -DPRAY_BUILD_TESTS=OFF -DPRAY_WITH_OPENCL=OFF \
  -DPRAY_WITH_MPI=OFF >/dev/null
cmake --build "$build" -j "${PRAY_JOBS:-$(nproc 2>/dev/null || echo 2)}" --target fuzz_all >/dev/null

out="$PRAY_ROOT/out/fuzz"
# Full stacks in the logs; a leak is a crash too.
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
failed=0
printf '%-8s %8s %12s %10s %8s %s\n' target seconds executions exec/s corpus crashes
for t in "${targets[@]}"; do
  dir="$out/$t"
  mkdir -p "$dir/corpus"
  rm -f "$dir"/crash-* "$dir"/leak-* "$dir"/timeout-* "$dir"/oom-*
  status=0
  # -timeout: one input over 10 s is a hang; -malloc_limit_mb: one allocation
  # over 512 MiB is a crash (inputs are at most a few KiB: no honest parse
  # of one needs that; a 2 GiB image from a 392-byte EXR passed the old cap,
  # which was the RSS limit of 2 GiB).
  "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=512 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$dir/" "$dir/corpus" "$PRAY_ROOT/fuzz/corpus/$t" \
    >"$dir/log" 2>&1 || status=$?
  execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log" | tail -1)"
  rate="$(sed -n 's/^stat::average_exec_per_sec: *//p' "$dir/log" | tail -1)"
  crashes="$(find "$dir" -maxdepth 1 \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' \
    -o -name 'oom-*' \) | wc -l)"
  corpus="$(find "$dir/corpus" -type f | wc -l)"
  if ((status != 0 || crashes > 0)); then
    failed=1
    crashes="$crashes (exit $status; see $dir/log)"
  fi
  printf '%-8s %8s %12s %10s %8s %s\n' "$t" "$seconds" "${execs:-?}" "${rate:-?}" "$corpus" "$crashes"
done
exit "$failed"
