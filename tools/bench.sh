#!/usr/bin/env bash
# tools/bench.sh — steps/second of the cpu and opencl backends side by side
# (a benchmark, not a test).  Medians over repeats, both cores, one run.
# Writes out/bench/bench.json and prints a table.
#   tools/bench.sh [--quick] [--repeats N] [--rounds R] [--scenes "cube:64 shell:64"] [--sizes "1024 2048"]
set -euo pipefail
. "$(dirname "$0")/setup.sh"
pray_build >/dev/null
exec "$PRAY_PYTHON" "$PRAY_ROOT/tools/bench.py" --pray "$PRAY_BUILD_DIR/pray" --out "$PRAY_ROOT/out/bench" "$@"
