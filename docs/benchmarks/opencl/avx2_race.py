#!/usr/bin/env python3
"""The AVX2 machine's code timed on an AVX-512 one (docs/benchmarks/opencl/NOTES.md).

    docs/benchmarks/opencl/avx2_race.py PRAY MESH [SIZE]

PRAY: a portable build (-DPRAY_NATIVE=OFF, so that Highway compiles its AVX2
target); MESH: a mesh file besides cube:64 (the 300 K-tet wavelet of
datasets/generate.py).  The cpu lanes kept to AVX2 (PRAY_CPU_LANES=avx2)
against PoCL's haswell kernel library (POCL_KERNELLIB_NAME=avx2, 8-wide
lanes) and its one-ray kernel, 3 rounds of 4-frame processes taking turns
(frame 0 dropped); prints Msteps/s, medians and best, and opencl / cpu.
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile

pray, mesh = sys.argv[1], sys.argv[2]
size = sys.argv[3] if len(sys.argv) > 3 else "1024"
scenes = [["--scene", "cube:64"], ["--mesh", mesh]]
paths = {"cpu-avx2": (["--backend", "cpu"], {"PRAY_CPU_LANES": "avx2"}),
         "opencl-haswell": (["--backend", "opencl"],
                            {"POCL_KERNELLIB_NAME": "avx2", "PRAY_OPENCL_LANE_WIDTH": "8"}),
         "opencl-ray-haswell": (["--backend", "opencl", "--variant", "ray"],
                                {"POCL_KERNELLIB_NAME": "avx2"})}
rates = {}
for _ in range(3):
    for scene in scenes:
        for name, (args, env) in paths.items():
            with tempfile.TemporaryDirectory() as d:
                stats = os.path.join(d, "s.json")
                subprocess.run([pray, "render", *scene, "--size", size, "--frames", "4", "--stride", "0",
                                "--stats", stats, "--quiet", *args], check=True, env={**os.environ, **env})
                with open(stats) as f:
                    s = json.load(f)
            for fr in s["frames"][1:]:
                rates.setdefault((scene[-1], name), []).append(
                    fr["steps"] / (fr["times_ms"]["render"] / 1e3) / 1e6)
for (scene, name), v in rates.items():
    print(f"{os.path.basename(scene):28s} {name:20s} median {statistics.median(v):7.1f} "
          f"best {max(v):7.1f} Msteps/s")
for scene in dict.fromkeys(k[0] for k in rates):
    c, o = rates[(scene, "cpu-avx2")], rates[(scene, "opencl-haswell")]
    print(f"opencl / cpu (AVX2 code) {os.path.basename(scene)}: median "
          f"{statistics.median(o) / statistics.median(c):.2f}, best {max(o) / max(c):.2f}")
