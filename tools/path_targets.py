#!/usr/bin/env python3
"""The race's targets, side by side: the default path against the others.

For each scene, the paths take turns (--rounds rounds, one process each of
--frames frames at one view, the first frame dropped); reported per path the
median render phase and Msteps/s, and the ratio default / fastest (target
>= 0.95).  Paths: default (no --backend: pray's raced, cached choice), cpu
with a thread a core, opencl (its default, the lanes kernel) and opencl
--variant ray.

    /usr/bin/python3 tools/path_targets.py [--pray build/pray] [--rounds 3] [--frames 4]
        [--scenes "wavelet=out/datasets/wavelet-t320000.vtk@1024 cube=scene:cube:32@768"]
        [--md docs/benchmarks/paths/path_targets.md]
"""
import os
import statistics
import time

from praytools.cli import study_parser
from praytools.machine import cpu_isa, cpu_name, git_commit
from praytools.runs import render_stats, source_args


def main():
    ap = study_parser(__doc__)
    ap.add_argument("--scenes", default="wavelet=out/datasets/wavelet-t320000.vtk@1024 "
                                        "cube=scene:cube:32@768")
    ap.add_argument("--rotate", default="20,30,0")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--frames", type=int, default=4)
    ap.add_argument("--md", default="", help="append the table to this markdown file")
    args = ap.parse_args()
    cores = len(os.sched_getaffinity(0))
    paths = {"default": [], "cpu": ["--backend", "cpu", "--devices", str(cores)],
             "opencl": ["--backend", "opencl"],
             "opencl-ray": ["--backend", "opencl", "--variant", "ray"]}
    lines = [f"### {time.strftime('%Y-%m-%d %H:%M')}, {cpu_name()} ({cpu_isa()}), {cores} cores, "
             f"pray {git_commit()}", "",
             f"Median render phase of {args.rounds} x {args.frames - 1} frames a path, paths "
             f"taking turns, view {args.rotate}.", "",
             "| scene | size | path | chosen | render ms | Msteps/s | / fastest |",
             "|---|---|---|---|---|---|---|"]
    for item in args.scenes.split():
        name, rest = item.split("=", 1)
        spec, size = rest.rsplit("@", 1)
        src = source_args(spec)
        base = src + ["--size", size, "--rotate", args.rotate]
        got = {p: [] for p in paths}
        chosen = {}
        for _ in range(args.rounds):
            for p, extra in paths.items():
                s = render_stats(args.pray, base + extra, args.frames)
                chosen[p] = s["config"].get("path", {}).get("chosen", "")
                got[p] += s["frames"][1:]
        med = {p: statistics.median(f["times_ms"]["render"] for f in fr) for p, fr in got.items()}
        fastest = min(med.values())
        for p, fr in got.items():
            rate = statistics.median(f["steps"] / f["times_ms"]["render"] / 1e3 for f in fr)
            lines.append(f"| {name} | {size} | {p} | {chosen[p]} | {med[p]:.0f} | {rate:.1f} | "
                         f"{fastest / med[p]:.2f} |")
        lines.append(f"| {name} | {size} | **default / fastest** | | | | "
                     f"**{fastest / med['default']:.2f}** |")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.md:
        with open(args.md, "a") as f:
            f.write("\n" + text)


if __name__ == "__main__":
    main()
