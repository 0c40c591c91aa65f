#!/usr/bin/env bash
# tools/demo.sh — the main job on a fresh machine: install what is missing,
# build Release, render the built-in demo scene as a short animation on this
# machine's cores (OpenCL on PoCL; MPI ranks when the build has MPI), and
# write the frames, stats.json and charts under out/demo/ with a one-screen
# summary.
#   tools/demo.sh [extra pray render options]
set -euo pipefail
. "$(dirname "$0")/setup.sh"
pray_install_packages
pray_build

out="$PRAY_ROOT/out/demo"
rm -rf "$out"
mkdir -p "$out"
frames="${PRAY_DEMO_FRAMES:-12}"
cores="$(nproc 2>/dev/null || echo 2)"
launch=()
if command -v mpirun >/dev/null && ((cores >= 2)); then
  # One rank per core, each with one OpenCL device whose PoCL runs one
  # thread, so that ranks do not oversubscribe the cores (docs/cluster.md).
  export POCL_MAX_PTHREAD_COUNT=1
  launch=(mpirun --oversubscribe -np "$cores" -x POCL_MAX_PTHREAD_COUNT -x POCL_CACHE_DIR)
fi
"${launch[@]}" "$PRAY_BUILD_DIR/pray" render --scene demo --size 512 --frames "$frames" --stride 6 \
  --rotate 70,0,0 --tf rainbow --density 0.6 --devices 1 --out "$out/frame_%04d.png" \
  --stats "$out/stats.json" "$@"
"$PRAY_PYTHON" "$PRAY_ROOT/tools/plot_stats.py" "$out/stats.json" "$out" --title "pray demo"
echo "frames     $out/frame_0000.png ... ($frames)"
