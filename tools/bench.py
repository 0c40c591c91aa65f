#!/usr/bin/env python3
"""Side-by-side throughput of pray's backends (called by tools/bench.sh).

For every scene x size, the backends take turns for --rounds rounds; each
turn renders --repeats frames in one process (frame 0 warms caches and PoCL's
kernel cache; its time is dropped).  Reported: the median over all measured
frames of a backend of the render phase's steps/second, plus the ratio
opencl / cpu.  Taking turns spreads the shared machine's load bursts over
both backends instead of letting one of them catch a burst alone.
"""
import argparse
import json
import os
import platform
import statistics
import subprocess
import tempfile


def cpu_name():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def render_stats(pray, args, frames, env=None):
    """The --stats JSON of one `pray render` process of `frames` frames at one
    view (--stride 0)."""
    with tempfile.TemporaryDirectory() as d:
        stats = os.path.join(d, "s.json")
        cmd = [pray, "render", *args, "--frames", str(frames), "--stride", "0", "--stats", stats,
               "--quiet"]
        subprocess.run(cmd, check=True, env=env)
        with open(stats) as f:
            return json.load(f)


def frames_of(pray, scene, size, backend, frames, extra):
    """(stats config, measured frames) of one process."""
    s = render_stats(pray, ["--scene", scene, "--size", str(size), "--backend", backend] + extra,
                     frames)
    return s["config"], (s["frames"][1:] if len(s["frames"]) > 1 else s["frames"])


def summarise(scene, size, backend, config, fr):
    sps = [f["steps"] / (f["times_ms"]["render"] / 1e3) for f in fr]
    tot = [f["times_ms"]["total"] for f in fr]
    return {"scene": scene, "size": size, "backend": backend,
            "devices": len(config.get("backend_devices", [])),
            "steps": fr[0]["steps"], "lost_rays": fr[0]["lost_rays"],
            "median_steps_per_s": statistics.median(sps), "median_total_ms": statistics.median(tot),
            "median_render_ms": statistics.median(f["times_ms"]["render"] for f in fr),
            "median_projection_ms": statistics.median(f["times_ms"]["projection"] for f in fr),
            "repeats": len(fr)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pray", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--scenes", default="cube:64 shell:64")
    ap.add_argument("--sizes", default="1024 2048")
    ap.add_argument("--backends", default="cpu opencl")
    ap.add_argument("--repeats", type=int, default=3, help="measured frames per process")
    ap.add_argument("--rounds", type=int, default=3, help="turns per backend, interleaved")
    ap.add_argument("--quick", action="store_true", help="one scene, 512^2, 3 repeats, 1 round")
    ap.add_argument("--extra", default="", help="extra pray render options")
    args = ap.parse_args()
    if args.quick:
        args.scenes, args.sizes, args.repeats, args.rounds = "cube:32", "512", 3, 1
    os.makedirs(args.out, exist_ok=True)
    rows = []
    for scene in args.scenes.split():
        for size in map(int, args.sizes.split()):
            backends = args.backends.split()
            got = {b: [] for b in backends}
            config = {}
            for _ in range(args.rounds):
                for backend in backends:
                    config[backend], fr = frames_of(args.pray, scene, size, backend,
                                                    args.repeats + 1, args.extra.split())
                    got[backend] += fr
            rows += [summarise(scene, size, b, config[b], got[b]) for b in backends]
    result = {"cpu": cpu_name(), "cores": os.cpu_count(), "rows": rows}
    with open(os.path.join(args.out, "bench.json"), "w") as f:
        json.dump(result, f, indent=2)
    print(f"# {result['cpu']}, {result['cores']} cores; medians of {args.rounds} x "
          f"{args.repeats} frames, backends taking turns")
    print(f"{'scene':10} {'size':>5} {'backend':8} {'Msteps/s':>9} {'render ms':>10} {'proj ms':>8} {'total ms':>9} {'lost':>5}")
    for r in rows:
        print(f"{r['scene']:10} {r['size']:5d} {r['backend']:8} {r['median_steps_per_s'] / 1e6:9.1f} "
              f"{r['median_render_ms']:10.1f} {r['median_projection_ms']:8.1f} {r['median_total_ms']:9.1f} {r['lost_rays']:5d}")
    by = {}
    for r in rows:
        by.setdefault((r["scene"], r["size"]), {})[r["backend"]] = r["median_steps_per_s"]
    for (scene, size), b in by.items():
        if "cpu" in b and "opencl" in b:
            print(f"ratio opencl/cpu {scene} {size}: {b['opencl'] / b['cpu']:.2f}")


if __name__ == "__main__":
    main()
