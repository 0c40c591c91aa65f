#!/usr/bin/env python3
"""Strong scaling on this machine and cluster-scale speedup by simulation.

    tools/scaling.py [--pray build/pray] [--out docs/benchmarks/cluster] [--quick]

1. Real runs (mpirun): 1 and 2 ranks x 1 and 2 devices (cpu backend, one
   thread per device), 1024^2 and 2048^2: median time per frame, efficiency
   against 1 rank x 1 device, message bytes vs raw.  -> strong_scaling.md
2. Figure 5.6 analogue: the time breakdown by phase of the 2-rank runs.
   -> fig56_breakdown.png
3. Cluster scale by simulation (docs/cluster.md states the model): pray
   plans the frame for P devices (--virtual-devices P) and reports each
   virtual device's measured cost and busy pixels; a model of the
   frame on P devices in nodes of --per-node devices, linked by a network of
   --latency-us and --bandwidth-gbps (10 GbE by default), gives the time per
   frame, the speedup over one device and the efficiency, for PRay (adaptive +
   Makespan) and the traditional parallel ray caster (regular 32x32 + random).
   -> fig517_speedup.png, model.md
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
# float RGBA + steps + path + status + first and last entry faces + the path
# before the last (span_codec.h, Float32 with the warped estimate, the
# default; 21 with --estimate last)
RECORD_BYTES = 16 + 4 + 4 + 1 + 4 + 4 + 4
PHASES = ["decomposition", "distribution", "rotation", "projection", "render", "encode", "send", "merge"]


def env_root():
    e = dict(os.environ)
    e.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    return e


def render(pray, args, np_=0):
    with tempfile.TemporaryDirectory() as d:
        stats = os.path.join(d, "s.json")
        cmd = [pray, "render", "--quiet", "--stats", stats] + args
        if np_:
            cmd = ["mpirun", "--oversubscribe", "-np", str(np_)] + cmd
        subprocess.run(cmd, check=True, env=env_root())
        with open(stats) as f:
            s = json.load(f)
    s["_command"] = (f"mpirun -np {np_} " if np_ else "") + "pray render " + " ".join(args)
    return s


def model_frame(frame, P, per_node, latency_s, bandwidth_Bps, ms_per_cost, merge_ms_per_byte):
    """Predicted ms of one frame on P devices (see docs/cluster.md)."""
    loads = frame["virtual_device_loads"]
    pixels = frame["virtual_device_pixels"]
    ranks = max(1, (P + per_node - 1) // per_node)
    # distribution: one plan per rank (tiles + sub-quadtree), sent by the master
    plan_bytes = 16 * frame["tiles"] / ranks + 36 * 2 * frame["tiles"] / ranks + 64
    t_dist = (ranks - 1) * (latency_s + plan_bytes / bandwidth_Bps) * 1e3
    # render: the slowest device
    t_render = max(loads) * ms_per_cost
    # messages: every rank but the master sends its busy pixels; the master's
    # link receives them one after the other once the slowest device is done
    bytes_total = 0.0
    for r in range(1, ranks):
        busy = sum(pixels[r * per_node:(r + 1) * per_node])
        bytes_total += busy * RECORD_BYTES + 8 * busy / 16 + 32  # spans ~ every 16 busy pixels
    t_send = ((ranks - 1) * latency_s + bytes_total / bandwidth_Bps) * 1e3 if ranks > 1 else 0.0
    t_merge = bytes_total * merge_ms_per_byte
    t_fixed = frame["times_ms"]["decomposition"] + frame["times_ms"]["rotation"]
    return t_fixed + t_dist + t_render + t_send + t_merge, bytes_total


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pray", default=os.path.join(ROOT, "build", "pray"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "benchmarks", "cluster"))
    ap.add_argument("--scene", default="shell:64")
    ap.add_argument("--scenes-model", default="cube:64 shell:64 post:64")
    ap.add_argument("--frames", type=int, default=6)
    ap.add_argument("--per-node", type=int, default=8)
    ap.add_argument("--latency-us", type=float, default=20.0)
    ap.add_argument("--bandwidth-gbps", type=float, default=9.4)
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    if args.quick:
        args.frames = 3
    os.makedirs(args.out, exist_ok=True)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    commands = []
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
    md = ["# Cluster mode: scaling", "",
          f"Machine: {os.cpu_count()} cores.  Generated by `tools/scaling.py`.", "",
          "## Strong scaling on this machine (real ranks)", "",
          "cpu backend, one thread per device; efficiency = T(1 rank x 1 device) / (T x ranks x devices). "
          "With 2 cores, 2 ranks x 2 devices runs 4 workers on 2 cores: its efficiency cannot exceed 50%.", "",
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

    # Fig 5.6: breakdown of the 2-rank runs.
    fig, ax = plt.subplots(figsize=(7, 4))
    labels, bottoms = [], None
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

    # 3. Simulation.
    Ps = [8, 16, 32, 64, 128, 256, 512] if not args.quick else [8, 64]
    latency = args.latency_us * 1e-6
    bandwidth = args.bandwidth_gbps * 1e9 / 8
    size = 2048 if not args.quick else 256
    curves = {}
    table = []
    for scene in args.scenes_model.split():
        # Calibration: one device's cost rate on this machine, in the same way
        # the model uses it (measured cost units per ms of device render).
        cal = render(args.pray, ["--scene", scene, "--size", str(size), "--backend", "cpu", "--devices", "1",
                                 "--frames", "3", "--stride", "2", "--virtual-devices", "1"])
        commands.append(cal["_command"])
        cf = cal["frames"][1:]
        ms_per_cost = statistics.median(f["devices"][0]["render_ms"] / f["virtual_device_loads"][0] for f in cf)
        t1 = statistics.median(f["virtual_device_loads"][0] * ms_per_cost + f["times_ms"]["rotation"] for f in cf)
        merge_ms_per_byte = 1.0 / 1.5e6  # decoding at ~1.5 GB/s (measured merge of the 2-rank runs is below)
        for label, extra in [("PRay", []), ("traditional", ["--tiles", "regular:32", "--assign", "random"])]:
            pts = []
            for P in Ps:
                s = render(args.pray, ["--scene", scene, "--size", str(size), "--backend", "cpu",
                                       "--frames", str(args.frames), "--stride", "2", "--virtual-devices", str(P)] + extra)
                commands.append(s["_command"])
                fr = s["frames"][1:]
                t = [model_frame(f, P, args.per_node, latency, bandwidth, ms_per_cost, merge_ms_per_byte) for f in fr]
                tp = statistics.median(x[0] for x in t)
                sp = t1 / tp
                pts.append((P, sp))
                table.append((scene, label, P, tp, sp, 100 * sp / P,
                              100 * statistics.median(f["virtual_load_imbalance"] for f in fr),
                              statistics.median(x[1] for x in t) / 1e6))
            curves[(scene, label)] = pts
    fig, axes = plt.subplots(1, len(args.scenes_model.split()), figsize=(4.2 * len(args.scenes_model.split()), 3.8),
                             squeeze=False)
    for ax, scene in zip(axes[0], args.scenes_model.split()):
        for label in ["PRay", "traditional"]:
            pts = curves[(scene, label)]
            ax.plot([p for p, _ in pts], [s for _, s in pts], "o-", label=label)
        ax.plot(Ps, Ps, "k:", label="ideal")
        ax.plot([64], [51], "r*", ms=10, label="dissertation best (Post, 64)")
        ax.set_xscale("log", base=2)
        ax.set_yscale("log", base=2)
        ax.set_xlabel("devices")
        ax.set_ylabel("speedup (model)")
        ax.set_title(f"{scene}, {size}^2")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "fig517_speedup.png"), dpi=110)
    plt.close(fig)
    md += ["## Figures 5.17-5.21: speedup at cluster scale (model)", "",
           f"Nodes of {args.per_node} devices, latency {args.latency_us} us, bandwidth {args.bandwidth_gbps} Gb/s "
           f"(10 GbE), {size}^2, frames 1-{args.frames - 1} of a 2-degree path.  The model is described in "
           "docs/cluster.md.", "", "![](fig517_speedup.png)", "",
           "| scene | method | devices | ms/frame | speedup | efficiency | imbalance | MB received |",
           "|---|---|---|---|---|---|---|---|"]
    for row in table:
        md.append("| {} | {} | {} | {:.1f} | {:.1f} | {:.0f}% | {:.1f}% | {:.2f} |".format(*row))
    md += ["", "## Commands", "", "```"] + commands + ["```", ""]
    with open(os.path.join(args.out, "scaling.md"), "w") as f:
        f.write("\n".join(md))
    print("\n".join(md))


if __name__ == "__main__":
    main()
