#!/usr/bin/env bash
# tools/demo.sh — the main job on a fresh machine: install what is missing,
# build Release, render the built-in demo scene as a short animation on this
# machine's cores in the fastest layout it has, and write the frames,
# stats.json and charts under out/demo/ with a one-screen summary.
#   tools/demo.sh [extra pray render options]
# The layout is chosen by measurement: one process on every core (pray's own
# race picks its path, docs/benchmarks/machines.md) against one MPI rank a
# core with one device each (when the build has MPI), three frames each;
# PRAY_DEMO_LAYOUT=single|ranks skips the race.
set -euo pipefail
. "$(dirname "$0")/setup.sh"
pray_install_packages
pray_build

out="$PRAY_ROOT/out/demo"
rm -rf "$out"
mkdir -p "$out"
frames="${PRAY_DEMO_FRAMES:-12}"
cores="$(nproc 2>/dev/null || echo 2)"
scene=(--scene demo --size 512 --stride 6 --rotate 70,0,0 --tf rainbow --density 0.6)

# The layouts: one process, or a rank a core whose PoCL runs one thread so
# that ranks do not oversubscribe the cores (docs/cluster.md).
single=("$PRAY_BUILD_DIR/pray")
ranks=()
if command -v mpirun >/dev/null && ((cores >= 2)) && "$PRAY_BUILD_DIR/pray" --help 2>/dev/null |
  grep -q render; then
  ranks=(env POCL_MAX_PTHREAD_COUNT=1 mpirun --oversubscribe -np "$cores" -x POCL_MAX_PTHREAD_COUNT
         -x POCL_CACHE_DIR -x PRAY_CACHE_DIR "$PRAY_BUILD_DIR/pray")
fi

# Median frame time (frames 1.. of a 3-frame run) of a layout, in ms:
#   layout_ms DEVICES COMMAND...   (DEVICES: a --devices value, or "" for the default)
layout_ms() {
  local stats="$out/layout.json" devices="$1"
  shift
  "$@" render "${scene[@]}" ${devices:+--devices "$devices"} --frames 3 --quiet \
    --stats "$stats" >/dev/null 2>&1 || { echo 1e9; return; }
  "$PRAY_PYTHON" -c "import json, statistics, sys
f = json.load(open(sys.argv[1]))['frames'][1:]
print(statistics.median(x['times_ms']['total'] for x in f))" "$stats"
}

layout="${PRAY_DEMO_LAYOUT:-}"
single_ms="" ranks_ms=""
if [[ -z $layout ]]; then
  single_ms="$(layout_ms "" "${single[@]}")"
  layout=single
  if ((${#ranks[@]})); then
    ranks_ms="$(layout_ms 1 "${ranks[@]}")"
    "$PRAY_PYTHON" -c "import sys; sys.exit(0 if float(sys.argv[1]) < float(sys.argv[2]) else 1)" \
      "$ranks_ms" "$single_ms" && layout=ranks
  fi
  rm -f "$out/layout.json"
fi
if [[ $layout == ranks && ${#ranks[@]} -gt 0 ]]; then
  launch=("${ranks[@]}")
  devices=(--devices 1)
  what="$cores MPI ranks x 1 device"
else
  launch=("${single[@]}")
  devices=()
  what="1 process, every core"
fi
"${launch[@]}" render "${scene[@]}" --frames "$frames" "${devices[@]}" \
  --out "$out/frame_%04d.png" --stats "$out/stats.json" "$@"
"$PRAY_PYTHON" "$PRAY_ROOT/tools/plot_stats.py" "$out/stats.json" "$out" --title "pray demo"
echo "layout     $what${single_ms:+ (raced: 1 process ${single_ms%.*} ms/frame${ranks_ms:+, $cores ranks ${ranks_ms%.*} ms/frame})}"
echo "frames     $out/frame_0000.png ... ($frames)"
