#!/usr/bin/env python3
"""Steps a second in perspective against parallel, for one view, on each path.

    /usr/bin/python3 tools/perspective_speed.py [--pray build/pray] [--rounds 5] [--size 512]
        [--out out/perspective_speed.json]

One explicit vtkCamera (position 0.6,0.9,4.2 looking at the origin, cube:32)
rendered with `--camera-view-angle 30` and with `--camera-parallel-scale 1.2`
on the default path and each backend and kernel variant, every (path, camera)
pair once a round, the rounds interleaved; the first frame of each process
dropped.  Prints a markdown table of the median Msteps/s of each pair and the
ratio perspective / parallel (issue 24's target: within 10%); writes the
samples as JSON.  The two cameras walk different numbers of steps, so steps a
second, not time, is compared.
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

CAMERAS = {"parallel": ["--camera-parallel-scale", "1.2"], "perspective": ["--camera-view-angle", "30"]}
PATHS = {"default": [], "cpu": ["--backend", "cpu"],
         "opencl ray": ["--backend", "opencl", "--variant", "ray"],
         "opencl lanes": ["--backend", "opencl", "--variant", "lanes"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pray", default=os.path.join(ROOT, "build", "pray"))
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "perspective_speed.json"))
    args = ap.parse_args()
    base = ["--scene", "cube:32", "--size", str(args.size), "--frames", "4", "--stride", "0", "--quiet",
            "--camera-position", "0.6,0.9,4.2", "--camera-focal-point", "0,0,0"]
    rates = {f"{p} | {c}": [] for p in PATHS for c in CAMERAS}
    steps = {}
    for _ in range(max(1, args.rounds)):
        for p, path in PATHS.items():
            for c, camera in CAMERAS.items():
                with tempfile.TemporaryDirectory() as d:
                    stats = os.path.join(d, "s.json")
                    subprocess.run([args.pray, "render"] + base + path + camera + ["--stats", stats], check=True)
                    with open(stats) as f:
                        frames = json.load(f)["frames"][1:]
                rates[f"{p} | {c}"] += [fr["steps"] / fr["times_ms"]["render"] / 1e3 for fr in frames]
                steps[f"{p} | {c}"] = frames[0]["steps"]
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as f:
        json.dump({"msteps_per_s": rates, "steps": steps}, f, indent=1)
    print("| path | parallel Msteps/s | perspective Msteps/s | perspective / parallel |")
    print("|---|---|---|---|")
    for p in PATHS:
        a = statistics.median(rates[f"{p} | parallel"])
        b = statistics.median(rates[f"{p} | perspective"])
        print(f"| {p} | {a:.1f} | {b:.1f} | {b / a:.2f} |")


if __name__ == "__main__":
    main()
