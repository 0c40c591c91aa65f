#!/usr/bin/env python3
"""Side-by-side throughput of pray's rendering paths (called by tools/bench.sh).

For every scene x size, the paths take turns for --rounds rounds; each turn
renders --repeats frames in one process (frame 0 warms caches and PoCL's
kernel cache; its time is dropped).  Reported: the median over all measured
frames of a path of the render phase's steps/second (and per core), plus the
ratios opencl / cpu and default / fastest.  Taking turns spreads the shared
machine's load bursts over the paths instead of letting one catch a burst.

Paths: "default" (no --backend: the raced, cached choice), "cpu", "opencl"
(the lanes kernel), "opencl-ray" (one ray a work-item).  With --record the
run's rows are appended to docs/benchmarks/machines.md under this machine's
CPU model, ISA and PoCL device (every machine's rows are kept there).
"""
import argparse
import json
import os
import statistics
import time

from praytools.machine import cpu_family, cpu_isa, cpu_name, git_commit
from praytools.runs import render_stats


PATHS = {"default": [], "cpu": ["--backend", "cpu"], "opencl": ["--backend", "opencl"],
         "opencl-ray": ["--backend", "opencl", "--variant", "ray"]}


MESH_SUFFIXES = (".vtk", ".vtu", ".pvtu", ".off", ".node", ".ele")


def scene_args(scene):
    """`--mesh FILE` for a mesh file (a path with a mesh suffix), else `--scene NAME`."""
    if scene.lower().endswith(MESH_SUFFIXES):
        return ["--mesh", scene]
    return ["--scene", scene]


def scene_name(scene):
    """A mesh file's name without folder and suffix; a built-in scene as given."""
    if scene.lower().endswith(MESH_SUFFIXES):
        return os.path.splitext(os.path.basename(scene))[0]
    return scene


def frames_of(pray, scene, size, path, frames, extra):
    """(stats config, measured frames) of one process."""
    s = render_stats(pray, scene_args(scene) + ["--size", str(size)] + PATHS[path] + extra, frames)
    return s["config"], (s["frames"][1:] if len(s["frames"]) > 1 else s["frames"])


def summarise(scene, size, backend, config, fr):
    sps = [f["steps"] / (f["times_ms"]["render"] / 1e3) for f in fr]
    tot = [f["times_ms"]["total"] for f in fr]
    chosen = config.get("path", {}).get("chosen", config.get("backend", ""))
    return {"scene": scene, "size": size, "backend": backend, "chosen": chosen,
            "devices": len(config.get("backend_devices", [])),
            "steps": fr[0]["steps"], "lost_rays": fr[0]["lost_rays"],
            "median_steps_per_s": statistics.median(sps), "best_steps_per_s": max(sps),
            "median_total_ms": statistics.median(tot),
            "median_render_ms": statistics.median(f["times_ms"]["render"] for f in fr),
            "median_projection_ms": statistics.median(f["times_ms"]["projection"] for f in fr),
            "repeats": len(fr)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pray", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--scenes", default="cube:64 shell:64",
                    help="built-in scenes and mesh files (.vtk, .vtu, ...), space-separated")
    ap.add_argument("--sizes", default="1024 2048")
    ap.add_argument("--backends", default="default cpu opencl opencl-ray",
                    help="paths: " + ", ".join(PATHS))
    ap.add_argument("--repeats", type=int, default=3, help="measured frames per process")
    ap.add_argument("--rounds", type=int, default=3, help="turns per backend, interleaved")
    ap.add_argument("--quick", action="store_true", help="one scene, 512^2, 3 repeats, 1 round")
    ap.add_argument("--extra", default="", help="extra pray render options")
    ap.add_argument("--record", metavar="MD", nargs="?", const="docs/benchmarks/machines.md",
                    help="append the rows to this machine's table (default docs/benchmarks/machines.md)")
    args = ap.parse_args()
    for b in args.backends.split():
        if b not in PATHS:
            ap.error(f"--backends: unknown path {b!r} ({', '.join(PATHS)})")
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
            rows += [summarise(scene_name(scene), size, b, config[b], got[b]) for b in backends]
    pocl = next((c["backend_devices"][0] for c in config.values()
                 if c.get("backend") == "opencl" and c.get("backend_devices")), "")
    cores = len(os.sched_getaffinity(0))
    for r in rows:
        r["median_steps_per_s_per_core"] = r["median_steps_per_s"] / cores
    family = cpu_family()  # a VM's bare "AMD EPYC" names no generation: the family does
    result = {"cpu": cpu_name() + (" (%s)" % family if family else ""), "isa": cpu_isa(),
              "pocl_device": pocl, "cores": cores,
              "commit": git_commit(), "date": time.strftime("%Y-%m-%d %H:%M"), "rows": rows}
    with open(os.path.join(args.out, "bench.json"), "w") as f:
        json.dump(result, f, indent=2)
    print(f"# {result['cpu']} ({result['isa']}, PoCL {pocl or '-'}), {cores} cores, "
          f"{result['commit']}; medians of {args.rounds} x {args.repeats} frames, paths taking turns")
    print(f"{'scene':10} {'size':>5} {'path':11} {'chosen':13} {'Msteps/s':>9} {'/core':>6} "
          f"{'render ms':>10} {'proj ms':>8} {'total ms':>9} {'lost':>5}")
    for r in rows:
        print(f"{r['scene']:10} {r['size']:5d} {r['backend']:11} {r['chosen']:13} "
              f"{r['median_steps_per_s'] / 1e6:9.1f} {r['median_steps_per_s_per_core'] / 1e6:6.1f} "
              f"{r['median_render_ms']:10.1f} {r['median_projection_ms']:8.1f} "
              f"{r['median_total_ms']:9.1f} {r['lost_rays']:5d}")
    for line in ratio_lines(rows):
        print(line)
    if args.record:
        record(args.record, result, args)


def ratio_lines(rows):
    """opencl / cpu and default / fastest per scene and size, of the medians and of the best
    frames."""
    by = {}
    for r in rows:
        by.setdefault((r["scene"], r["size"]), {})[r["backend"]] = (r["median_steps_per_s"],
                                                                   r["best_steps_per_s"])
    out = []
    for (scene, size), b in by.items():
        def ratio(x, y):
            return f"median {b[x][0] / b[y][0]:.2f}, best {b[x][1] / b[y][1]:.2f}"
        if "cpu" in b and "opencl" in b:
            out.append(f"ratio opencl/cpu {scene} {size}: {ratio('opencl', 'cpu')}")
        if "default" in b and len(b) > 1:
            fastest = max(b, key=lambda k: b[k][0])
            out.append(f"ratio default/fastest {scene} {size}: {ratio('default', fastest)}")
    return out


def record(path, result, args):
    """Appends this run under its machine's heading (created when new)."""
    heading = f"## {result['cpu']} ({result['isa']}, PoCL device {result['pocl_device'] or '-'})"
    lines = open(path).read().splitlines() if os.path.exists(path) else [
        "# tools/bench.sh on every machine it ran on", "",
        "Appended by `tools/bench.sh --record` (tools/bench.py); one table a machine, every run's "
        "rows kept. Msteps/s: median of the render phase over the measured frames; /core: divided "
        "by the CPUs the process may use.", ""]
    rows = [f"| {result['date']} | {result['commit']} | {r['scene']} | {r['size']} | {r['backend']} | "
            f"{r['chosen']} | {r['median_steps_per_s'] / 1e6:.1f} | "
            f"{r['median_steps_per_s_per_core'] / 1e6:.1f} | {r['median_render_ms']:.0f} | "
            f"{r['lost_rays']} |" for r in result["rows"]]
    if heading not in lines:
        if lines and lines[-1] != "":
            lines.append("")
        lines += [heading, "", f"{result['cores']} cores.", "",
                  "| date | commit | scene | size | path | chosen | Msteps/s | /core | render ms | lost |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        at = len(lines)
    else:
        at = lines.index(heading) + 1
        while at < len(lines) and not lines[at].startswith("## "):
            at += 1
        while lines[at - 1] == "":
            at -= 1
    lines[at:at] = rows
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"recorded in {path}")


if __name__ == "__main__":
    main()
