#!/usr/bin/env python3
"""Time and steps against the visible fraction: pray with --cull on and off.

For each mesh and each threshold t, the transfer function is the base preset
(rainbow) with its opacity zero below s = t (control points at t and t + 1e-3
make the step); pray renders it with --cull on and --cull off, the two taking
turns for --rounds rounds of --frames frames at one view (frame 0 of a process
warms up and is dropped).  Reported per point: the visible fraction of the
tets (stats.json mesh.culling), steps, the render phase's median time and
steps per second, the image difference on/off (RMSE), lost rays.

    /usr/bin/python3 tools/cull_study.py [--meshes "wavelet=PATH post=scene:post:64"]
        [--thresholds 0,0.3,0.6,0.9] [--size 512] [--rounds 2] [--frames 3]
        [--out out/cull] [--doc docs/benchmarks/culling]

Writes OUT/results.json, and DOC/culling.md with DOC/culling.png (time and
steps against the visible fraction, one line a mesh).  A benchmark, not a
test: run it on a quiet machine; the CPU model is written with the figures.
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

from praytools.cli import study_parser
from praytools.machine import cpu_name, git_commit
from praytools.runs import compare, render_stats, source_args

RAINBOW = [(0.00, 0.10, 0.00, 0.60, 0.0), (0.20, 0.00, 0.40, 1.00, 0.6),
           (0.40, 0.00, 0.90, 0.60, 1.2), (0.60, 0.60, 1.00, 0.00, 1.8),
           (0.80, 1.00, 0.60, 0.00, 2.6), (1.00, 1.00, 0.05, 0.00, 4.0)]


def rainbow_at(s):
    for (s0, *v0), (s1, *v1) in zip(RAINBOW, RAINBOW[1:]):
        if s0 <= s <= s1:
            u = (s - s0) / (s1 - s0)
            return [a + u * (b - a) for a, b in zip(v0, v1)]
    return list(RAINBOW[-1][1:])


def threshold_tf(t):
    """The rainbow with opacity 0 below t, as the lines of a --tf file."""
    if t <= 0:
        pts = RAINBOW
    else:
        pts = [(s, r, g, b, 0.0) for s, r, g, b, a in RAINBOW if s < t]
        pts.append((t, *rainbow_at(t)[:3], 0.0))
        t1 = min(1.0, t + 1e-3)
        pts.append((t1, *rainbow_at(t1)))
        pts += [p for p in RAINBOW if p[0] > t1]
    return "".join(f"{s:.6f} {r:.6f} {g:.6f} {b:.6f} {a:.6f}\n" for s, r, g, b, a in pts)


def main():
    ap = study_parser(__doc__)
    ap.add_argument("--meshes", default="wavelet=out/datasets/wavelet-t320000.vtk "
                    "post=scene:post:64 bracket=out/datasets/bracket-small.vtk")
    ap.add_argument("--thresholds", default="0,0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9")
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--rotate", default="20,30,0")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--frames", type=int, default=3, help="frames a process (the first dropped)")
    ap.add_argument("--extra", default="", help="more pray render options")
    ap.add_argument("--out", default="out/cull")
    ap.add_argument("--doc", default="docs/benchmarks/culling")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    meshes = [m.split("=", 1) for m in args.meshes.split()]
    thresholds = [float(t) for t in args.thresholds.split(",")]
    points = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, spec in meshes:
            if not spec.startswith("scene:") and not os.path.exists(spec):
                print(f"cull_study: {spec} missing (datasets/generate.py makes it); skipped")
                continue
            for t in thresholds:
                tf = os.path.join(tmp, f"tf_{t:.2f}.txt")
                with open(tf, "w") as f:
                    f.write(threshold_tf(t))
                base = source_args(spec) + ["--size", str(args.size), "--rotate", args.rotate,
                                            "--tf", tf] + args.extra.split()
                got = {"on": [], "off": []}
                stats = {}
                for _ in range(args.rounds):
                    for mode in ("on", "off"):
                        stats[mode] = render_stats(args.pray, base + ["--cull", mode], args.frames)
                        got[mode] += stats[mode]["frames"][1:]
                images = {}
                for mode in ("on", "off"):
                    images[mode] = os.path.join(tmp, f"{mode}.exr")
                    subprocess.run([args.pray, "render", *base, "--cull", mode, "--quiet", "--out",
                                    images[mode]], check=True)
                diff = compare(args.pray, images["on"], images["off"])
                culling = stats["on"]["mesh"]["culling"]
                p = {"mesh": name, "threshold": t, "tets": stats["on"]["mesh"]["tets"],
                     "visible_fraction": culling["visible_fraction"],
                     "build_ms": culling["build_ms"], "rmse_on_off": diff["rmse"],
                     "max_abs_on_off": diff["max_abs"],
                     "path": stats["on"]["config"]["path"]["chosen"]}
                for mode in ("on", "off"):
                    fr = got[mode]
                    p[f"steps_{mode}"] = fr[0]["steps"]
                    p[f"lost_{mode}"] = max(f["lost_rays"] for f in fr)
                    p[f"render_ms_{mode}"] = statistics.median(f["times_ms"]["render"] for f in fr)
                    p[f"total_ms_{mode}"] = statistics.median(f["times_ms"]["total"] for f in fr)
                    p[f"msteps_per_s_{mode}"] = statistics.median(
                        f["steps"] / f["times_ms"]["render"] / 1e3 for f in fr)
                points.append(p)
                print(f"{name:8} t={t:.2f} visible {p['visible_fraction']:.3f} steps "
                      f"{p['steps_on'] / max(1, p['steps_off']):.3f}x time "
                      f"{p['total_ms_on'] / p['total_ms_off']:.3f}x "
                      f"Msteps/s {p['msteps_per_s_on']:.1f} / {p['msteps_per_s_off']:.1f} "
                      f"rmse {p['rmse_on_off']:.1e} lost {p['lost_on']}", flush=True)
    result = {"cpu": cpu_name(), "cores": len(os.sched_getaffinity(0)), "commit": git_commit(),
              "date": time.strftime("%Y-%m-%d %H:%M"), "size": args.size, "rotate": args.rotate,
              "rounds": args.rounds, "frames": args.frames, "points": points}
    with open(os.path.join(args.out, "results.json"), "w") as f:
        json.dump(result, f, indent=2)
    write_doc(result, args)


def write_doc(result, args):
    os.makedirs(args.doc, exist_ok=True)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for name in dict.fromkeys(p["mesh"] for p in result["points"]):
        pts = [p for p in result["points"] if p["mesh"] == name]
        x = [p["visible_fraction"] for p in pts]
        ax1.plot(x, [p["total_ms_on"] / p["total_ms_off"] for p in pts], "o-", label=name)
        ax1.plot(x, [p["steps_on"] / max(1, p["steps_off"]) for p in pts], "x:", color=ax1.lines[-1].get_color())
        ax2.plot(x, [p["msteps_per_s_on"] for p in pts], "o-", label=f"{name} on")
        ax2.plot(x, [p["msteps_per_s_off"] for p in pts], "x:", color=ax2.lines[-1].get_color(), label=f"{name} off")
    ax1.set_xlabel("visible fraction of the tets")
    ax1.set_ylabel("--cull on / off (o: frame time, x: steps)")
    ax1.set_xlim(0, 1.02)
    ax1.set_ylim(0, 1.1)
    ax1.grid(alpha=0.3)
    ax1.legend()
    ax2.set_xlabel("visible fraction of the tets")
    ax2.set_ylabel("Msteps/s (render phase)")
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=7)
    fig.suptitle(f"culling, {result['cpu']}, {result['size']}^2, {result['commit']}")
    fig.tight_layout()
    fig.savefig(os.path.join(args.doc, "culling.png"), dpi=110)
    md = [f"# Culling: time against the visible fraction ({result['date']})", "",
          f"`tools/cull_study.py` on **{result['cpu']}** ({result['cores']} cores), pray "
          f"{result['commit']}, {result['size']}^2 at {result['rotate']}, median of "
          f"{result['rounds']} x {result['frames'] - 1} frames a mode, on and off taking turns. "
          "The transfer function is the rainbow with its opacity zero below the threshold.", "",
          "![time and steps against the visible fraction](culling.png)", "",
          "| mesh | tets | threshold | visible | steps on/off | time on/off | Msteps/s on | Msteps/s off | build ms | RMSE on/off | lost |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    for p in result["points"]:
        md.append(f"| {p['mesh']} | {p['tets']} | {p['threshold']:.1f} | {p['visible_fraction']:.3f} | "
                  f"{p['steps_on'] / max(1, p['steps_off']):.3f} | {p['total_ms_on'] / p['total_ms_off']:.3f} | "
                  f"{p['msteps_per_s_on']:.1f} | {p['msteps_per_s_off']:.1f} | {p['build_ms']:.1f} | "
                  f"{p['rmse_on_off']:.1e} | {p['lost_on']} |")
    md += ["", "Command: `/usr/bin/python3 tools/cull_study.py " + " ".join(sys.argv[1:]) + "`", ""]
    with open(os.path.join(args.doc, "culling.md"), "w") as f:
        f.write("\n".join(md))
    print(f"wrote {args.doc}/culling.md and culling.png")


if __name__ == "__main__":
    main()
