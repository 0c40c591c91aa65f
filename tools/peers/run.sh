#!/usr/bin/env bash
# tools/peers/run.sh — pray side by side with VTK 9 and ParaView 5.11 (Debian packages).
# Installs what is missing (apt-get only then), builds pray if needed, makes the datasets and
# runs tools/peers/run_peers.py (arguments are passed on, e.g. --quick or --sizes 512).
# Writes out/peers/ and docs/benchmarks/peers.md + charts.  Takes ~15 minutes on 2 cores.
#
# Why ParaView's packages and not python3-vtk9: python3-paraview conflicts with python3-vtk9,
# and ParaView's bundled VTK (9.2, importable as vtkmodules from /usr/bin/python3) has every
# mapper we compare (Bunyk, ZSweep, projected tetrahedra), so one install gives both peers.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
PKGS=(paraview python3-paraview xvfb xauth mesa-utils libgl1-mesa-dri openmpi-bin
      python3-numpy python3-matplotlib python3-scipy python3-meshio python3-gmsh gmsh tetgen)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=""; [[ $(id -u) -ne 0 ]] && sudo="sudo"
  echo "peers: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
if [[ ! -x "$ROOT/build/pray" ]]; then
  cmake -S "$ROOT" -B "$ROOT/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  make -C "$ROOT/build" -j1 pray
fi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
exec /usr/bin/python3 "$ROOT/tools/peers/run_peers.py" "$@"
