#!/usr/bin/env python3
"""Time a frame of a reused pray.Mesh against the CLI's steady frame.

    PYTHONPATH=build/python /usr/bin/python3 docs/benchmarks/python/frame_time.py \\
        [--pray build/pray] [--scene post:48] [--size 512] [--frames 12] [--repeats 5]

Interleaved, `repeats` times (each side first in every other run): the CLI
renders the scene's animation (`--frames N --stride D --stats`, no output
file) and Python renders the same N frames on one pray.Mesh, a call a frame
(`rotate=(0, D f, 0)`).  Per run it takes the median over frames 1..N-1
(frame 0 sets up: backend, culling, plan) of the CLI's stats.json
times_ms.total and of Python's wall time per render() call (the whole call: options parsed, the frame rendered
on its thread, the image handed over as a NumPy array) and of the C++ frame
time the Python call reports (mesh.last_stats).  The summary has the
median over runs and the best run of each side (other work on the machine
only slows a run down).  Writes frame_time.json beside this file (or --out)
and prints the ratios.
"""

import argparse
import json
import os
import platform
import statistics
import subprocess
import tempfile
import time

import pray


def cli_frames(binary, scene, size, frames, stride, options):
    with tempfile.TemporaryDirectory() as tmp:
        stats = os.path.join(tmp, "stats.json")
        subprocess.run([binary, "render", "--scene", scene, "--size", str(size), "--frames",
                        str(frames), "--stride", str(stride), "--stats", stats, "--quiet",
                        *options], check=True)
        with open(stats) as f:
            doc = json.load(f)
    return [fr["times_ms"]["total"] for fr in doc["frames"]], doc["config"]["path"]["chosen"]


def python_frames(mesh, size, frames, stride, kwargs):
    wall, inner = [], []
    for f in range(frames):
        started = time.perf_counter()
        pray.render(mesh, size=size, rotate=(0, stride * f, 0), **kwargs)
        wall.append((time.perf_counter() - started) * 1e3)
        inner.append(mesh.last_stats["frames"][0]["times_ms"]["total"])
    return wall, inner


def machine():
    """The CPU as /proc/cpuinfo names it, its family, and the CPUs this process may use."""
    fields = {}
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                key, _, value = line.partition(":")
                fields.setdefault(key.strip(), value.strip())
    except OSError:
        pass
    return {"cpu": fields.get("model name", platform.machine()),
            "family": fields.get("cpu family"), "cpus": len(os.sched_getaffinity(0))}


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--pray", default=os.path.join(here, "..", "..", "..", "build", "pray"))
    p.add_argument("--scene", default="post:48")
    p.add_argument("--size", type=int, default=512)
    p.add_argument("--frames", type=int, default=12)
    p.add_argument("--stride", type=float, default=5.0)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--backend", default=None, help="as --backend (default: the CLI's, auto)")
    p.add_argument("--out", default=os.path.join(here, "frame_time.json"))
    a = p.parse_args()
    options, kwargs = [], {}
    if a.backend:
        options, kwargs = ["--backend", a.backend], {"backend": a.backend}

    runs = []
    load_before = os.getloadavg()
    for r in range(a.repeats):
        def python_side():
            mesh = pray.scene(a.scene)  # a new mesh each run: frame 0 sets up as the CLI's does
            return mesh, python_frames(mesh, a.size, a.frames, a.stride, kwargs)

        if r % 2 == 0:  # each side first in every other run
            cli, path = cli_frames(a.pray, a.scene, a.size, a.frames, a.stride, options)
            mesh, (wall, inner) = python_side()
        else:
            mesh, (wall, inner) = python_side()
            cli, path = cli_frames(a.pray, a.scene, a.size, a.frames, a.stride, options)
        run = {"cli_ms": statistics.median(cli[1:]), "python_call_ms": statistics.median(wall[1:]),
               "python_frame_ms": statistics.median(inner[1:]), "path": path,
               "cli_frames_ms": cli, "python_calls_ms": wall, "python_inner_ms": inner,
               "setups": mesh.info["setups"]}
        run["ratio_call"] = run["python_call_ms"] / run["cli_ms"]
        run["ratio_frame"] = run["python_frame_ms"] / run["cli_ms"]
        runs.append(run)
        print(f"run {r}: CLI {run['cli_ms']:.1f} ms, Python call {run['python_call_ms']:.1f} ms "
              f"(x{run['ratio_call']:.3f}), its frame {run['python_frame_ms']:.1f} ms "
              f"(x{run['ratio_frame']:.3f}), path {path}")
    summary = {k: statistics.median(r[k] for r in runs)
               for k in ("cli_ms", "python_call_ms", "python_frame_ms", "ratio_call",
                         "ratio_frame")}
    # Other work on the machine only slows a run down: the best run of each
    # side is the least disturbed.
    best = {k: min(r[k] for r in runs) for k in ("cli_ms", "python_call_ms", "python_frame_ms")}
    summary.update({"best_" + k: v for k, v in best.items()})
    summary["best_ratio_call"] = best["python_call_ms"] / best["cli_ms"]
    summary["best_ratio_frame"] = best["python_frame_ms"] / best["cli_ms"]
    print("median of the runs: " + ", ".join(f"{k} {v:.3f}" for k, v in summary.items()))
    doc = {"scene": a.scene, "size": a.size, "frames": a.frames, "stride": a.stride,
           "repeats": a.repeats, "backend": a.backend or "auto", "machine": machine(),
           "load_average": {"before": load_before, "after": os.getloadavg()}, "summary": summary,
           "runs": runs}
    with open(a.out, "w") as f:
        json.dump(doc, f, indent=1)


if __name__ == "__main__":
    main()
