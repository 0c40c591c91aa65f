#!/usr/bin/env python3
"""Chapter 5 of the dissertation on our scenes: load balance and projection.

    tools/balance_study.py [--pray build/pray] [--out docs/benchmarks/balance] [--quick]

Runs pray over 20-frame animation paths and writes, under --out, the tables
and matplotlib charts below plus balance.md (with the command lines):
  table54.md          Table 5.4: adaptive tile cost std-dev as % of regular 32x32,
                      strides 2, 6, 10, 14, 18 degrees
  fig58_estimate.png  Figs 5.8-5.10: per-pixel cost estimate error per frame
  fig57_p_sweep.png   Fig 5.7: p from 1.1 to 4.0 (time per frame, tiles,
                      imbalance at 64 virtual devices)
  fig512_imbalance.png Figs 5.12-5.16: load imbalance vs devices, PRay
                      (adaptive + Makespan) vs regular 32x32 + random
  table57_projection.md Tables 5.7-5.9: projection time of all / tiles /
                      quadtree at 1024^2, 2048^2, 4096^2 (this machine's 2 devices)
  table57_devices.md  the same per device when P = 8, 64, 256 devices share the
                      frame (build/tests/projection_study), fig57_projection_devices.png
  fig511_tiles.png    Fig 5.11: the tile decomposition over a rendered frame
Every number comes from pray's --stats JSON of a run made by this script
(or from build/tests/projection_study's JSON).

    tools/balance_study.py --only projection-devices

reruns the per-device projection part alone and replaces its section in
balance.md.
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile

from praytools import ROOT
from praytools.machine import cpu_model
from praytools.cli import study_parser
from praytools.runs import render as run_render


def render(pray, args, keep=None):
    """Runs pray render with args; returns the stats JSON (a copy kept at `keep`)."""
    return run_render(pray, args, keep=keep)


# Held-out meshes tools/datasets/fetch.sh puts under out/datasets, by short name.
DATASETS = {"wavelet": "wavelet-small.vtk", "bracket": "bracket-small.vtk"}


def source(scene):
    """The render options that load `scene`: a generated scene (cube:64), a
    dataset's short name (DATASETS) or a mesh file."""
    if scene in DATASETS:
        return ["--mesh", os.path.relpath(os.path.join(ROOT, "out", "datasets", DATASETS[scene]))]
    if os.path.splitext(scene)[1] in (".vtk", ".vtu", ".pvtu", ".off", ".node", ".ele"):
        return ["--mesh", scene]
    return ["--scene", scene]


def default_scenes():
    """The dissertation-like scenes, and the held-out CAD part and wavelet when fetched."""
    held = [name for name, f in DATASETS.items() if os.path.exists(os.path.join(ROOT, "out", "datasets", f))]
    return " ".join(["cube:64", "shell:64", "post:64"] + held)


MARK_BEGIN, MARK_END = "<!-- projection-devices -->", "<!-- /projection-devices -->"


def projection_devices(args, plt, scene, sizes, counts):
    """Tables 5.7-5.9 per device at P devices: build/tests/projection_study."""
    tool = os.path.join(os.path.dirname(args.pray), "tests", "projection_study")
    rows, commands = [], []
    for size in sizes:
        cmd = [tool, scene, str(size), ",".join(str(c) for c in counts)]
        commands.append(" ".join(["build/tests/projection_study"] + cmd[1:]))
        runs = []
        for _ in range(3):  # median of 3
            out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
            runs.append([json.loads(line) for line in out.splitlines() if line.strip()])
        for k, c in enumerate(counts):
            r = dict(runs[0][k])
            for scheme in ["traditional", "tiles", "quadtree"]:
                r[scheme] = {key: statistics.median(run[k][scheme][key] for run in runs)
                             for key in ["max_ms", "mean_ms"]}
            rows.append(r)
    lines = ["| size | devices | tiles | traditional / device | faces-per-tile (max device) | "
             "faces-per-quadtree (max device) | traditional / quadtree |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        a, t, q = (r[k]["max_ms"] for k in ["traditional", "tiles", "quadtree"])
        lines.append(f"| {r['size']}^2 | {r['devices']} | {r['tile_count']} | {a:.1f} ms | {t:.2f} ms | {q:.2f} ms | "
                     f"{a / q:.0f}x |")
    with open(os.path.join(args.out, "table57_devices.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for size in sizes:
        sel = [r for r in rows if r["size"] == size]
        ax.plot([r["devices"] for r in sel], [r["traditional"]["max_ms"] / r["quadtree"]["max_ms"] for r in sel],
                "o-", label=f"{size}^2")
    ax.axhline(20, color="grey", ls=":", lw=1)
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("devices sharing the frame")
    ax.set_ylabel("traditional / faces-per-quadtree (slowest device)")
    ax.set_title(f"{scene}: projection time per device")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "fig57_projection_devices.png"), dpi=110)
    plt.close(fig)
    return [MARK_BEGIN, "## Tables 5.7-5.9 per device: P devices share the frame", "",
            "In the dissertation's traditional scheme every rendering thread projects every visible "
            "face over the whole screen, so a device's projection time does not shrink with P; with "
            "faces-per-quadtree a device projects only the faces that meet its sub-quadtree, into its "
            "own tiles. `build/tests/projection_study` builds the adaptive quadtree from a rendered "
            "frame's steps, assigns it to P devices by Makespan and times each device's projection on "
            "one core, one device after the other (median of 3 runs); the frame waits for the slowest "
            "device, so the table gives the maximum over devices.", ""] + lines + [
            "", "![](fig57_projection_devices.png)", "", "```"] + commands + ["```", MARK_END, ""]


def mean(xs):
    xs = [x for x in xs if x is not None]
    return sum(xs) / len(xs) if xs else float("nan")


def main():
    ap = study_parser(__doc__, "balance")
    ap.add_argument("--scenes", default=None,
                    help="scenes, dataset names (wavelet, bracket) or mesh files (default: cube:64 shell:64 "
                         "post:64 and the fetched datasets)")
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--backend", default="cpu")
    ap.add_argument("--quick", action="store_true", help="small sizes and few frames (a smoke run)")
    ap.add_argument("--only", choices=["projection-devices"], help="run one part and update balance.md")
    args = ap.parse_args()
    if args.scenes is None:
        args.scenes = default_scenes()
    if args.quick:
        args.scenes, args.size, args.frames = "shell:32", 256, 5
    os.makedirs(args.out, exist_ok=True)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scenes = args.scenes.split()
    device_sizes = [1024, 2048, 4096] if not args.quick else [256, 512]
    device_counts = [8, 64, 256] if not args.quick else [8, 64]
    if args.only == "projection-devices":
        section = projection_devices(args, plt, scenes[0], device_sizes, device_counts)
        path = os.path.join(args.out, "balance.md")
        old = open(path).read() if os.path.exists(path) else ""
        if MARK_BEGIN in old:
            head, rest = old.split(MARK_BEGIN, 1)
            new = head + "\n".join(section) + rest.split(MARK_END, 1)[1].lstrip("\n")
        else:
            at = old.find("## Fig 5.11")
            new = (old[:at] + "\n".join(section) + "\n" + old[at:]) if at >= 0 else old + "\n".join(section)
        with open(path, "w") as f:
            f.write(new)
        print("\n".join(section))
        return 0
    base = ["--size", str(args.size), "--backend", args.backend, "--frames", str(args.frames)]
    commands = []
    md = ["# Load balance and projection on our scenes (chapter 5 analogues)", "",
          f"Machine: {cpu_model()}, {os.cpu_count()} cores; backend `{args.backend}`; {args.size}^2; "
          f"{args.frames}-frame paths.  Generated by `tools/balance_study.py`.", ""]

    # Table 5.4 + Figs 5.8-5.10: strides.
    strides = [2, 6, 10, 14, 18]
    table = {}
    est = {}   # the default estimate at cluster scale: warped, 64 virtual devices
    last = {}  # the dissertation's: the same pixel's cost in the last frame
    for scene in scenes:
        for stride in strides:
            s = render(args.pray, source(scene) + ["--stride", str(stride), "--virtual-devices", "64"] + base)
            commands.append(s["_command"])
            fr = s["frames"][1:]
            table[(scene, stride)] = mean(f["tile_cost_stddev_vs_regular32"] for f in fr)
            est[(scene, stride)] = [f["estimate_error"] for f in fr]
            s = render(args.pray, source(scene) + ["--stride", str(stride), "--virtual-devices", "64",
                                                   "--estimate", "last"] + base)
            commands.append(s["_command"])
            last[(scene, stride)] = [f["estimate_error"] for f in s["frames"][1:]]
    lines = ["| scene | " + " | ".join(f"{s} deg" for s in strides) + " |",
             "|---|" + "---|" * len(strides)]
    for scene in scenes:
        lines.append(f"| {scene} | " + " | ".join(f"{100 * table[(scene, s)]:.1f}%" for s in strides) + " |")
    with open(os.path.join(args.out, "table54.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    md += ["## Table 5.4: tile cost standard deviation, adaptive vs regular 32x32", "",
           "Coefficient of variation of the measured tile costs of the adaptive decomposition (planned "
           "for 64 virtual devices) as a percentage of that of a regular 32x32 division of the same frame "
           "(mean over frames 1..).",
           ""] + lines + [""]

    fig, ax = plt.subplots(figsize=(8, 4))
    for k, stride in enumerate([2, 10, 18]):
        e, l = est[(scenes[0], stride)], last[(scenes[0], stride)]
        ax.plot(range(1, len(e) + 1), [100 * x for x in e], "o-", color=f"C{k}",
                label=f"stride {stride} deg, warped")
        ax.plot(range(1, len(l) + 1), [100 * x for x in l], "x--", color=f"C{k}",
                label=f"stride {stride} deg, last frame's")
    ax.set_xlabel("frame")
    ax.set_ylabel("mean |estimated - actual| / actual (%)")
    ax.set_title(f"cost estimate error per pixel ({scenes[0]}, Figs 5.8-5.10)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "fig58_estimate.png"), dpi=110)
    plt.close(fig)
    md += ["## Figs 5.8-5.10: cost estimate error", "",
           "Mean per-pixel |estimated - actual| / actual over frames 1.., a pixel estimated busy that came "
           "out empty counting 1: the default estimate at 64 virtual devices (the last frame's costs warped "
           "to the new camera, docs/algorithms.md) / the dissertation's (`--estimate last`, the same "
           "pixel's cost in the last frame).", "", "![](fig58_estimate.png)", "",
           "| stride | " + " | ".join(scenes) + " |", "|---|" + "---|" * len(scenes)]
    for stride in strides:
        md.append(f"| {stride} deg | " + " | ".join(
            f"{100 * mean(est[(sc, stride)]):.1f}% / {100 * mean(last[(sc, stride)]):.1f}%" for sc in scenes) + " |")
    md.append("")

    # Fig 5.7: p sweep (64 virtual devices).
    ps = [1.1, 1.5, 2.0, 2.5, 2.9, 3.2, 3.6, 4.0] if not args.quick else [1.5, 2.9, 4.0]
    sweep = []
    for p in ps:
        s = render(args.pray, source(scenes[0]) + ["--stride", "2", "--p", str(p),
                               "--virtual-devices", "64"] + base)
        commands.append(s["_command"])
        fr = s["frames"][1:]
        sweep.append({"p": p, "total_ms": statistics.median(f["times_ms"]["total"] for f in fr),
                      "tiles": mean(f["tiles"] for f in fr),
                      "vimb": mean(f["virtual_load_imbalance"] for f in fr),
                      "decomp": mean(f["times_ms"]["decomposition"] + f["times_ms"]["distribution"] for f in fr)})
    fig, ax1 = plt.subplots(figsize=(8, 4))
    ax1.plot([r["p"] for r in sweep], [r["total_ms"] for r in sweep], "o-", color="C0", label="time per frame (2 cores)")
    ax1.set_xlabel("p (eq. 4.9)")
    ax1.set_ylabel("median ms per frame", color="C0")
    ax2 = ax1.twinx()
    ax2.plot([r["p"] for r in sweep], [100 * r["vimb"] for r in sweep], "s--", color="C1", label="imbalance, 64 virtual devices")
    ax2.set_ylabel("load imbalance at 64 devices (%)", color="C1")
    ax1.set_title(f"p sweep ({scenes[0]}, Fig 5.7)")
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "fig57_p_sweep.png"), dpi=110)
    plt.close(fig)
    md += ["## Fig 5.7: the p parameter", "", "![](fig57_p_sweep.png)", "",
           "| p | tiles | ms/frame | decomposition+distribution ms | imbalance @64 |", "|---|---|---|---|---|"]
    for r in sweep:
        md.append(f"| {r['p']} | {r['tiles']:.0f} | {r['total_ms']:.0f} | {r['decomp']:.2f} | {100 * r['vimb']:.2f}% |")
    md.append("")

    # Figs 5.12-5.16: imbalance vs devices.
    devices = [2, 4, 8, 16, 32, 64, 128, 256] if not args.quick else [2, 16, 64]
    curves = {}
    tiles = {}  # (scene, label) -> mean tiles a device, per device count
    share = {}
    for scene in scenes:
        for label, extra in [("PRay (adaptive + Makespan)", []),
                             ("regular 32x32 + random", ["--tiles", "regular:32", "--assign", "random"])]:
            ys, ts = [], []
            for p in devices:
                s = render(args.pray, source(scene) + ["--stride", "2", "--virtual-devices", str(p)] + extra + base)
                commands.append(s["_command"])
                fr = s["frames"][1:]
                ys.append(mean(f["virtual_load_imbalance"] for f in fr))
                ts.append(mean(f["tiles"] / p for f in fr))
                if label.startswith("PRay") and p == 64:
                    share[scene] = mean((f["times_ms"]["decomposition"] + f["times_ms"]["distribution"]) /
                                        f["times_ms"]["total"] for f in fr)
            curves[(scene, label)] = ys
            tiles[(scene, label)] = ts
    fig, axes = plt.subplots(2, len(scenes), figsize=(4 * len(scenes), 6.6), squeeze=False)
    for k, scene in enumerate(scenes):
        for label in ["PRay (adaptive + Makespan)", "regular 32x32 + random"]:
            axes[0][k].plot(devices, [100 * y for y in curves[(scene, label)]], "o-", label=label)
            axes[1][k].plot(devices, tiles[(scene, label)], "o-", label=label)
        for ax in (axes[0][k], axes[1][k]):
            ax.set_xscale("log", base=2)
            ax.set_xlabel("devices (virtual)")
        axes[1][k].set_yscale("log")
        axes[0][k].axhline(3, color="grey", ls=":", lw=1)
        axes[1][k].axhline(16, color="grey", ls=":", lw=1)
        axes[0][k].set_ylabel("load imbalance (%)")
        axes[1][k].set_ylabel("tiles a device")
        axes[0][k].set_title(os.path.basename(scene))
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "fig512_imbalance.png"), dpi=110)
    plt.close(fig)
    md += ["## Figs 5.12-5.16: load imbalance (eq. 4.10) vs devices", "",
           "Tiles planned for P devices and assigned with estimated costs; imbalance judged with the "
           "measured costs of the same frame (steps + 1 per pixel).", "", "![](fig512_imbalance.png)", "",
           "| scene | devices | PRay | PRay tiles a device | 32x32 random | reduction |",
           "|---|---|---|---|---|---|"]
    for scene in scenes:
        for i, p in enumerate(devices):
            a = curves[(scene, "PRay (adaptive + Makespan)")][i]
            b = curves[(scene, "regular 32x32 + random")][i]
            t = tiles[(scene, "PRay (adaptive + Makespan)")][i]
            md.append(f"| {scene} | {p} | {100 * a:.2f}% | {t:.1f} | {100 * b:.2f}% | {100 * (1 - a / b):.0f}% |")
    md += ["", "Decomposition + distribution share of the frame time at 64 virtual devices: " +
           ", ".join(f"{sc} {100 * v:.2f}%" for sc, v in share.items()), ""]

    # Tables 5.7-5.9: projection schemes.
    sizes = [1024, 2048, 4096] if not args.quick else [256, 512]
    proj = {}
    for size in sizes:
        for scheme in ["all", "tiles", "quadtree"]:
            s = render(args.pray, source(scenes[0]) + ["--size", str(size), "--backend", args.backend,
                                   "--frames", "3", "--stride", "2", "--projection", scheme])
            commands.append(s["_command"])
            fr = s["frames"][1:]
            proj[(size, scheme)] = (statistics.median(f["times_ms"]["projection"] for f in fr),
                                    statistics.median(f["times_ms"]["total"] for f in fr))
    lines = ["| size | traditional (all) | faces-per-tile | faces-per-quadtree | all / quadtree |",
             "|---|---|---|---|---|"]
    for size in sizes:
        a, t, q = (proj[(size, k)][0] for k in ["all", "tiles", "quadtree"])
        lines.append(f"| {size}^2 | {a:.1f} ms ({100 * a / proj[(size, 'all')][1]:.1f}%) | "
                     f"{t:.1f} ms ({100 * t / proj[(size, 'tiles')][1]:.1f}%) | "
                     f"{q:.1f} ms ({100 * q / proj[(size, 'quadtree')][1]:.1f}%) | {a / q:.1f}x |")
    with open(os.path.join(args.out, "table57_projection.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    md += ["## Tables 5.7-5.9: face projection time", "",
           f"{scenes[0]}, median of frames 1-2, projection phase (and its share of the frame).", ""] + lines + [""]
    md += projection_devices(args, plt, scenes[0], device_sizes, device_counts)

    # Fig 5.11: decomposition over a frame.
    with tempfile.TemporaryDirectory() as d:
        img = os.path.join(d, "f_%04d.png")
        s = render(args.pray, source(scenes[0]) + ["--size", "512", "--backend", args.backend, "--frames", "2",
                               "--stride", "2", "--stats-tiles", "--out", img])
        commands.append(s["_command"])
        im = plt.imread(os.path.join(d, "f_0001.png"))
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.imshow(im)
    for t in s["frames"][1]["tile_list"]:
        x0, y0, x1, y1 = t["rect"]
        ax.add_patch(plt.Rectangle((x0 - 0.5, y0 - 0.5), x1 - x0, y1 - y0, fill=False, lw=0.4,
                                   color="white"))
    ax.set_axis_off()
    ax.set_title(f"{scenes[0]}: {len(s['frames'][1]['tile_list'])} tiles (Fig 5.11)")
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "fig511_tiles.png"), dpi=110)
    plt.close(fig)
    md += ["## Fig 5.11: tile decomposition", "", "![](fig511_tiles.png)", "", "## Commands", "", "```"]
    md += commands + ["```", ""]
    with open(os.path.join(args.out, "balance.md"), "w") as f:
        f.write("\n".join(md))
    print("\n".join(md[:60]))


if __name__ == "__main__":
    sys.exit(main())
