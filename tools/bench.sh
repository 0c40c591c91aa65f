#!/usr/bin/env bash
# tools/bench.sh — steps/second of the rendering paths (default, cpu, opencl lanes / one ray) side by side
# (a benchmark, not a test).  Medians over repeats, both cores, one run.
# Writes out/bench/bench.json and prints a table.
#   tools/bench.sh [--quick] [--record] [--repeats N] [--rounds R] [--scenes "cube:64 shell:64"] [--sizes "1024 2048"] [--backends "default cpu opencl opencl-ray"]
# --record appends the rows to docs/benchmarks/machines.md under this machine (CPU model, ISA, PoCL device).
set -euo pipefail
. "$(dirname "$0")/setup.sh"
pray_build >/dev/null
exec "$PRAY_PYTHON" "$PRAY_ROOT/tools/bench.py" --pray "$PRAY_BUILD_DIR/pray" --out "$PRAY_ROOT/out/bench" "$@"
