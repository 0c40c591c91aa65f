#!/usr/bin/env python3
"""Strong scaling on this machine and cluster-scale speedup by simulation.

    tools/scaling.py [--pray build/pray] [--out docs/benchmarks/cluster] [--quick]
                     [--meshes A.vtk,B.vtk] [--sizes 1024,2048,4096] [--skip-real]

1. Real runs (mpirun): 1 and 2 ranks x 1 and 2 devices (cpu backend, one
   thread per device), 1024^2 and 2048^2: median time per frame, efficiency
   against 1 rank x 1 device, message bytes vs raw.
2. Figure 5.6 analogue: the time breakdown by phase of the 2-rank runs.
   -> fig56_breakdown.png
3. Messages: 2 ranks x 1 device planned for 64 devices (--virtual-devices 64:
   the cells and tiles of a 64-device frame), PNG and EXR output, at each
   size: bytes a busy pixel a leader sent (message_bytes over the leaders'
   rays) and the master's merge rate.
4. Cluster scale by simulation (docs/cluster.md states the model): pray
   plans the frame for P devices (--virtual-devices P), serially and with
   --pipeline, and reports each virtual device's measured cost and busy
   pixels; a model of the frame on P devices in nodes of --per-node
   devices, on 10 GbE and on 100 Gb/s InfiniBand, fed by the measured
   planning on the critical path and the measured bytes a busy pixel, gives
   the time per frame, the speedup over one device and the efficiency, with
   the dissertation's PRay beside it (Table 5.3: 35-52x on 64 cores at
   4096^2) and, at the smaller sizes, the traditional parallel ray caster
   (regular 32x32 tiles, random assignment).
   -> fig517_speedup.png, scaling.md, scaling.json (the table), scaling_runs.json
   (the frames it was computed from)
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile

from praytools import ROOT
from praytools.machine import cpu_family, cpu_name

PHASES = ["decomposition", "distribution", "rotation", "projection", "render", "encode", "send", "merge"]
# Table 5.3 (sequential / PRay ms, 64 cores, 4096^2): SPX, Delta, Fighter, Post, Torso
DISSERTATION_64 = {"SPX": 176235.03 / 4211.99, "Delta": 196235.08 / 4524.09, "Fighter": 153251.76 / 4412.00,
                   "Post": 328853.07 / 6381.46, "Torso": 188054.98 / 4489.75}
NETWORKS = [  # name, latency (s), usable bandwidth (bytes/s)
    ("10 GbE", 20e-6, 9.4e9 / 8),
    ("100 Gb/s IB", 1.5e-6, 95e9 / 8),
]


def env_root():
    e = dict(os.environ)
    e.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    return e


def render(pray, args, np_=0, out=None):
    with tempfile.TemporaryDirectory() as d:
        stats = os.path.join(d, "s.json")
        cmd = [pray, "render", "--quiet", "--stats", stats] + args
        if out:
            cmd += ["--out", os.path.join(d, out)]
        if np_:
            cmd = ["mpirun", "--oversubscribe", "-np", str(np_)] + cmd
        subprocess.run(cmd, check=True, env=env_root())
        with open(stats) as f:
            s = json.load(f)
    s["_command"] = (f"mpirun -np {np_} " if np_ else "") + "pray render " + " ".join(args) + (
        f" --out F.{out.split('.')[-1]}" if out else "")
    return s


def machine():
    """'AMD EPYC (family 26 model 2, Zen 5), 2 vCPUs': a VM's model name can be as bare as the
    vendor's; the family names the generation."""
    family = cpu_family()
    zen = {"23": ", Zen or Zen 2", "25": ", Zen 3 or Zen 4", "26": ", Zen 5"}.get(
        family.split()[1] if family else "", "") if "AMD" in cpu_name() else ""
    return f"{cpu_name()} ({family or 'family unknown'}{zen}), {os.cpu_count()} vCPUs"


def model_frame(frame, P, per_node, network, bytes_per_pixel, merge_cost_per_byte, pipelined,
                cells_threads):
    """Predicted ms of one frame on P devices and its bytes received (see docs/cluster.md)."""
    _, latency, bandwidth = network
    loads = frame["virtual_device_loads"]
    pixels = frame["virtual_device_pixels"]
    # one device's rate, measured in the same run: the real devices' render
    # time over the cost they rendered
    rate = sum(d["render_ms"] for d in frame["devices"]) / max(1e-9, sum(loads))
    ranks = max(1, (P + per_node - 1) // per_node)
    # distribution: one plan per rank (tiles + sub-quadtree), sent by the master
    plan_bytes = 16 * frame["tiles"] / ranks + 36 * 2 * frame["tiles"] / ranks + 64
    t_dist = (ranks - 1) * (latency + plan_bytes / bandwidth) * 1e3
    t_render = max(loads) * rate  # the slowest device
    # planning the devices wait for: all of a serial plan; of a plan made
    # while the frame before rendered on the P devices, what it took longer
    t = frame["times_ms"]
    plan_ms = t["decomposition"] + t["distribution"]  # one process: no plans sent
    t_plan = max(0.0, plan_ms - t_render) if pipelined else t["plan_critical"]
    # messages: every rank but the master sends its busy pixels; the master's
    # link receives them one after the other once the slowest device is done
    busy = sum(sum(pixels[r * per_node:(r + 1) * per_node]) for r in range(1, ranks))
    bytes_total = busy * bytes_per_pixel
    t_send = ((ranks - 1) * latency + bytes_total / bandwidth) * 1e3 if ranks > 1 else 0.0
    # decoding, in this run's own rate: the merge's cost a byte was measured
    # in units of the rendering's (both move with the machine's load alike)
    t_merge = bytes_total * merge_cost_per_byte * rate
    # each rank sums its rays into the next estimate's cells after its tiles
    # (cells_ms: the whole frame's, on this run's cells_threads), a node's
    # share on as many cores as it has devices
    cpu_cells = frame.get("cells_ms", 0.0) * cells_threads
    t_cells = cpu_cells / P
    total = t_plan + t["rotation"] + t_dist + t_render + t_cells + t_send + t_merge
    one = sum(loads) * rate + t["rotation"] + cpu_cells
    return total, one, bytes_total, t_plan


def real_scaling(args, commands, md, plt):
    sizes = [1024, 2048] if not args.quick else [256]
    configs = [(1, 1), (1, 2), (2, 1), (2, 2)]
    real = {}
    for size in sizes:
        for np_, dev in configs:
            a = ["--scene", args.scene, "--size", str(size), "--backend", "cpu", "--devices", str(dev),
                 "--frames", str(args.frames), "--stride", "2"]
            s = render(args.pray, a, np_=np_)
            commands.append(s["_command"])
            fr = s["frames"][1:]
            real[(size, np_, dev)] = {
                "total": statistics.median(f["times_ms"]["total"] - f.get("write_ms", 0) for f in fr),
                "phases": {p: statistics.median(f["times_ms"][p] for f in fr) for p in PHASES},
                "message": statistics.median((f["message_bytes"] or 0) for f in fr),
                "raw": statistics.median(f["raw_bytes"] for f in fr),
                "imbalance": statistics.median(f["load_imbalance"] for f in fr)}
    md += ["## Strong scaling on this machine (real ranks)", "",
           f"{args.scene}, cpu backend, one thread per device; efficiency = T(1 rank x 1 device) / "
           "(T x ranks x devices).  With 2 cores, 2 ranks x 2 devices runs 4 workers on 2 cores: its "
           "efficiency cannot exceed 50%.", "",
           "| size | ranks x devices | ms/frame | speedup | efficiency | load imbalance | message / raw |",
           "|---|---|---|---|---|---|---|"]
    for size in sizes:
        base = real[(size, 1, 1)]["total"]
        for np_, dev in configs:
            r = real[(size, np_, dev)]
            sp = base / r["total"]
            ratio = f"{100 * r['message'] / r['raw']:.1f}%" if r["raw"] else "n/a (1 rank)"
            md.append(f"| {size}^2 | {np_} x {dev} | {r['total']:.0f} | {sp:.2f} | {100 * sp / (np_ * dev):.0f}% | "
                      f"{100 * r['imbalance']:.1f}% | {ratio} |")
    md.append("")
    fig, ax = plt.subplots(figsize=(7, 4))
    keys = [(size, 2, dev) for size in sizes for dev in (1, 2)]
    xs = range(len(keys))
    bottom = [0.0] * len(keys)
    for p in PHASES:
        vals = [real[k]["phases"][p] for k in keys]
        if max(vals) <= 0.01:
            continue
        ax.bar(xs, vals, bottom=bottom, label=p)
        bottom = [b + v for b, v in zip(bottom, vals)]
    ax.set_xticks(list(xs))
    ax.set_xticklabels([f"{k[0]}^2, 2x{k[2]}" for k in keys])
    ax.set_ylabel("ms per frame (measured on the master)")
    ax.set_title(f"time breakdown, {args.scene} (Figure 5.6)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "fig56_breakdown.png"), dpi=110)
    plt.close(fig)
    md += ["## Figure 5.6: time breakdown (2 ranks)", "", "![](fig56_breakdown.png)", "",
           "| run | " + " | ".join(PHASES) + " |", "|---|" + "---|" * len(PHASES)]
    for k in keys:
        md.append(f"| {k[0]}^2, 2 x {k[2]} | " + " | ".join(f"{real[k]['phases'][p]:.1f}" for p in PHASES) + " |")
    md.append("")


def source(mesh):
    return ["--mesh", mesh] if os.path.exists(mesh) else ["--scene", mesh]


def name(mesh):
    return os.path.basename(mesh).split(".")[0].split("-")[0]


def message_rates(args, mesh, size, commands):
    """Bytes a busy pixel a leader sent, PNG and EXR, and the merge ms a byte."""
    out = {}
    for fmt in ["png", "exr"]:
        # the master's device given a twentieth of the leader's speed: it is soon done, and
        # decodes the leader's result alone rather than beside its own tiles' rendering
        s = render(args.pray, source(mesh) + ["--size", str(size), "--backend", "cpu", "--devices", "1",
                               "--frames", "3", "--stride", "2", "--virtual-devices", "64",
                               "--device-weights", "0.05,1"], np_=2, out="m_%d." + fmt)
        commands.append(s["_command"])
        fr = s["frames"][1:]
        sent = [sum(r["rays"] for r in f["ranks"][1:]) for f in fr]
        out[fmt] = {
            "bytes_per_pixel": statistics.median(f["message_bytes"] / max(1, n) for f, n in zip(fr, sent)),
            "whole_image": statistics.median(f["message_bytes_per_busy_pixel"] for f in fr),
            "merge_ms_per_byte": statistics.median(f["times_ms"]["merge"] / max(1, f["message_bytes"])
                                                   for f in fr),
            # the same in units of the run's rendering: cost units a byte
            "merge_cost_per_byte": statistics.median(
                f["times_ms"]["merge"] / max(1, f["message_bytes"]) /
                (sum(d["render_ms"] for d in f["devices"]) / max(1e-9, sum(f["virtual_device_loads"])))
                for f in fr)}
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pray", default=os.path.join(ROOT, "build", "pray"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "benchmarks", "cluster"))
    ap.add_argument("--scene", default="shell:64", help="the real runs' scene")
    ap.add_argument("--meshes", default=",".join(os.path.join(ROOT, "out", "datasets", m) for m in
                                                 ["bracket-t330000.vtk", "wavelet-t300000.vtk"]),
                    help="the model's meshes (datasets/generate.py --tets 330000 bracket, --tets 300000 wavelet)")
    ap.add_argument("--sizes", default="1024,2048,4096")
    ap.add_argument("--frames", type=int, default=4)
    ap.add_argument("--per-node", type=int, default=8)
    ap.add_argument("--skip-real", action="store_true", help="leave out the real-rank runs (1 and 2)")
    ap.add_argument("--model-from", help="a scaling_runs.json: model its frames instead of rendering them")
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    sizes = [int(x) for x in args.sizes.split(",")]
    meshes = args.meshes.split(",")
    Ps = [8, 16, 32, 64, 128, 256, 512]
    if args.quick:
        args.frames, sizes, Ps, meshes = 3, [256], [8, 64], ["cube:16"]
    os.makedirs(args.out, exist_ok=True)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    commands = []
    md = ["# Cluster mode: scaling", "",
          f"Machine: {machine()}, shared with other builds while this ran.  Generated by "
          "`tools/scaling.py`.", ""]
    if not args.skip_real:
        real_scaling(args, commands, md, plt)

    # 3. Messages and merge rate at each size, for the first mesh.
    messages = {size: message_rates(args, meshes[0], size, commands) for size in sizes}
    # The master's decoding cost a byte, in units of the rendering's, the
    # median of the sizes' runs.
    merge_cost_per_byte = {fmt: statistics.median(messages[size][fmt]["merge_cost_per_byte"]
                                                  for size in sizes) for fmt in ["png", "exr"]}
    md += ["## Messages (measured)", "",
           f"2 ranks x 1 device planned for 64 devices ({name(meshes[0])}), frames 1-2, the master's "
           "device given a twentieth of the leader's speed (`--device-weights 0.05,1`: the leader renders "
           "most of the frame): bytes of the sub-images over the pixels with a ray the leader sent "
           "(colour in the output's precision, 8 bytes a span, the cells' sums), over the busy pixels of "
           "the whole image, and the master's decoding time a byte.", "",
           "| size | output | bytes / busy pixel sent | bytes / busy pixel of the image | merge ns / byte |",
           "|---|---|---|---|---|"]
    for size in sizes:
        for fmt in ["png", "exr"]:
            m = messages[size][fmt]
            md.append(f"| {size}^2 | {fmt.upper()} | {m['bytes_per_pixel']:.2f} | {m['whole_image']:.2f} | "
                      f"{1e6 * m['merge_ms_per_byte']:.2f} |")
    md.append("")

    # 4. Simulation.
    rows, curves, raw = [], {}, []
    # the threads add_frame_cells sums a frame's rays on here (render/frame_cells.cpp)
    cells_threads = len(os.sched_getaffinity(0))
    saved = None
    if args.model_from:
        with open(args.model_from) as f:
            saved = json.load(f)
        commands.append(f"# the model's frames below were rendered before, read from {args.model_from}")
    for mesh in meshes:
        for size in sizes:
            msg = messages[size]
            methods = [("PRay", [], False), ("PRay --pipeline", ["--pipeline"], True)]
            if size < 4096 and mesh == meshes[0]:
                methods.append(("traditional", ["--tiles", "regular:32", "--assign", "random"], False))
            for label, extra, pipelined in methods:
                for P in Ps:
                    key = {"mesh": name(mesh), "size": size, "method": label, "P": P}
                    run_args = source(mesh) + ["--size", str(size), "--backend", "cpu", "--frames",
                                               str(args.frames), "--stride", "2", "--virtual-devices",
                                               str(P)] + extra
                    if saved is not None:
                        fr = next(r["frames"] for r in saved if all(r[k] == v for k, v in key.items()))
                        commands.append("pray render " + " ".join(run_args))
                    else:
                        s = render(args.pray, run_args)
                        commands.append(s["_command"])
                        fr = s["frames"][2:] if pipelined else s["frames"][1:]
                    raw.append(key | {"frames": [
                        {k: f[k] for k in ["times_ms", "tiles", "virtual_device_loads", "virtual_device_pixels",
                                           "virtual_load_imbalance", "estimate_error", "cells_ms"]
                         if k in f} |
                        {"devices": [{"render_ms": d["render_ms"]} for d in f["devices"]]} for f in fr]})
                    for net in NETWORKS:
                        for fmt in (["png", "exr"] if net is NETWORKS[-1] and label == "PRay" else ["png"]):
                            res = [model_frame(f, P, args.per_node, net, msg[fmt]["bytes_per_pixel"],
                                               merge_cost_per_byte[fmt], pipelined, cells_threads)
                                   for f in fr]
                            tp = statistics.median(r[0] for r in res)
                            t1 = statistics.median(r[1] for r in res)
                            sp = t1 / tp
                            rows.append({"mesh": name(mesh), "size": size, "method": label, "P": P,
                                         "network": net[0], "output": fmt.upper(), "ms": tp, "speedup": sp,
                                         "efficiency": sp / P,
                                         "imbalance": statistics.median(f["virtual_load_imbalance"] for f in fr),
                                         "plan_ms": statistics.median(r[3] for r in res),
                                         "mb": statistics.median(r[2] for r in res) / 1e6})
                            if fmt == "png":
                                curves.setdefault((name(mesh), size, label, net[0]), []).append((P, sp / P))

    fig, axes = plt.subplots(1, len(sizes), figsize=(4.4 * len(sizes), 4.0), squeeze=False)
    for ax, size in zip(axes[0], sizes):
        for (mesh, sz, label, net), pts in sorted(curves.items()):
            if sz != size or (label == "traditional" and net != NETWORKS[0][0]):
                continue
            style = "-" if "IB" in net else "--"
            marker = {"PRay": "o", "PRay --pipeline": "s", "traditional": "x"}[label]
            ax.plot([p for p, _ in pts], [100 * e for _, e in pts], style, marker=marker, ms=4,
                    label=f"{mesh}, {label}, {net}")
        if size == 4096:
            effs = [100 * v / 64 for v in DISSERTATION_64.values()]
            ax.plot([64] * len(effs), effs, "r*", ms=8, label="dissertation PRay, 64 cores (Table 5.3)")
        ax.set_xscale("log", base=2)
        ax.set_ylim(0, 105)
        ax.set_xlabel("devices")
        ax.set_ylabel("efficiency % (model)")
        ax.set_title(f"{size}^2, PNG output")
    axes[0][-1].legend(fontsize=5.5, loc="lower left")
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "fig517_speedup.png"), dpi=110)
    plt.close(fig)

    last = args.frames - 1
    dissertation = ", ".join(f"{k} {v:.1f}x" for k, v in DISSERTATION_64.items())
    lo, hi = 100 * min(DISSERTATION_64.values()) / 64, 100 * max(DISSERTATION_64.values()) / 64
    md += ["## Figures 5.17-5.21: efficiency at cluster scale (model)", "",
           f"Nodes of {args.per_node} devices, one rank a node; 10 GbE (20 us, 9.4 Gb/s) and 100 Gb/s "
           f"InfiniBand (1.5 us, 95 Gb/s); frames 1-{last} of a 2-degree path (--pipeline: frames 2-{last}, "
           "the ones planned while the frame before rendered).  The planning on the critical path is the "
           "measured `times_ms.plan_critical` of a serial plan; a pipelined plan costs what it takes longer "
           "than the modelled frame before.  Messages: the measured bytes a busy pixel sent (above), "
           "decoded at the measured rate, taken relative to the rendering's in the same runs "
           f"({merge_cost_per_byte['png']:.2g} cost units a byte for PNG, {merge_cost_per_byte['exr']:.2g} for "
           "EXR: a byte costs what that much of a step's work does), so that both move with the machine's "
           "load alike.  The model is described in docs/cluster.md.  "
           f"The dissertation's PRay (Table 5.3, 4096^2, 64 cores): {dissertation} (efficiency "
           f"{lo:.0f}-{hi:.0f}%).", "",
           "![](fig517_speedup.png)", "",
           "| mesh | size | method | devices | network | output | ms/frame | speedup | efficiency | "
           "imbalance | plan on the critical path ms | MB received |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append("| {mesh} | {size}^2 | {method} | {P} | {network} | {output} | {ms:.1f} | {speedup:.1f} | "
                  "{eff:.0f}% | {imb:.1f}% | {plan_ms:.2f} | {mb:.2f} |".format(
                      eff=100 * r["efficiency"], imb=100 * r["imbalance"], **r))
    md += ["", "## Commands", "", "```"] + commands + ["```", ""]
    with open(os.path.join(args.out, "scaling.md"), "w") as f:
        f.write("\n".join(md))
    with open(os.path.join(args.out, "scaling.json"), "w") as f:
        json.dump({"cpu": machine(), "messages": messages, "merge_cost_per_byte": merge_cost_per_byte,
                   "rows": rows}, f, indent=0)
    with open(os.path.join(args.out, "scaling_runs.json"), "w") as f:  # the model's inputs, per frame
        json.dump(raw, f)
    print("\n".join(md[-len(rows) - 8:]))


if __name__ == "__main__":
    main()
