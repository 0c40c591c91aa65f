#!/usr/bin/env python3
"""Charts and a one-screen summary from a pray stats.json.

    plot_stats.py STATS.json OUTDIR [--title TEXT]

Writes OUTDIR/timing.png (per-frame time breakdown, the Figure 5.6 phases),
OUTDIR/balance.png (load imbalance and estimate error per frame) and prints a
short summary.  matplotlib is optional: without it only the summary prints.
"""
import argparse
import json
import os
import sys

PHASES = ["decomposition", "distribution", "rotation", "projection", "render", "encode", "send",
          "merge"]


def summary(stats):
    frames = stats["frames"]
    cfg = stats["config"]
    mesh = stats["mesh"]
    lines = []
    lines.append(f"scene      {cfg.get('scene') or cfg.get('mesh')}: {mesh['tets']} tets, "
                 f"{mesh['vertices']} vertices, {mesh['external_faces']} boundary faces, "
                 f"{mesh['bytes_per_tet']:.1f} B/tet")
    devices = cfg.get("backend_devices") or []
    lines.append(f"backend    {cfg['backend']} x {len(devices)} device(s)"
                 + (f", {cfg.get('ranks', 1)} rank(s)" if cfg.get("ranks") else "")
                 + f", {cfg['precision']}, integrator {cfg['integrator']}, tiles {cfg['tiles']}")
    lines.append(f"image      {cfg['width']}x{cfg['height']}, {len(frames)} frame(s), "
                 f"stride {cfg['stride']} deg")
    tot = [f["times_ms"]["total"] for f in frames]
    steps = sum(f["steps"] for f in frames)
    render_ms = sum(f["times_ms"]["render"] for f in frames)
    lines.append(f"time       mean {sum(tot) / len(tot):.1f} ms/frame (min {min(tot):.1f}, "
                 f"max {max(tot):.1f}); {steps / max(render_ms, 1e-9) / 1e3:.1f} Msteps/s in render")
    mean_phase = {p: sum(f["times_ms"][p] for f in frames) / len(frames) for p in PHASES}
    lines.append("phases     " + ", ".join(f"{p} {v:.1f}" for p, v in mean_phase.items() if v > 0.05))
    imb = [f["load_imbalance"] for f in frames if f.get("load_imbalance") is not None]
    if imb:
        lines.append(f"balance    load imbalance (eq. 4.10) mean {sum(imb) / len(imb):.3f}, "
                     f"max {max(imb):.3f}")
    est = [f["estimate_error"] for f in frames if f.get("estimate_error") is not None]
    if est:
        lines.append(f"estimate   mean per-pixel cost estimate error {100 * sum(est) / len(est):.1f}%")
    lost = sum(f["lost_rays"] for f in frames)
    rays = sum(f["rays"] for f in frames)
    lines.append(f"rays       {rays} entered, {steps} steps, lost_rays {lost}")
    mb = [f["message_bytes"] for f in frames if f.get("message_bytes") is not None]
    if mb:
        raw = sum(f["raw_bytes"] for f in frames)
        lines.append(f"messages   {sum(mb)} bytes encoded vs {raw} raw ({100 * sum(mb) / max(raw, 1):.1f}%)")
    return "\n".join(lines)


def charts(stats, outdir, title):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot_stats: matplotlib not available, no charts", file=sys.stderr)
        return []
    frames = stats["frames"]
    idx = [f["index"] for f in frames]
    fig, ax = plt.subplots(figsize=(8, 4))
    bottom = [0.0] * len(frames)
    for p in PHASES:
        vals = [f["times_ms"][p] for f in frames]
        if max(vals) <= 0:
            continue
        ax.bar(idx, vals, bottom=bottom, label=p)
        bottom = [b + v for b, v in zip(bottom, vals)]
    ax.plot(idx, [f["times_ms"]["total"] for f in frames], "k.-", label="total")
    ax.set_xlabel("frame")
    ax.set_ylabel("ms (measured on rank 0)")
    ax.set_title(title or "time per frame by phase")
    ax.legend(fontsize=7, ncol=3)
    fig.tight_layout()
    timing = os.path.join(outdir, "timing.png")
    fig.savefig(timing, dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 3.5))
    imb = [f.get("load_imbalance") for f in frames]
    ax.plot(idx, [v if v is not None else float("nan") for v in imb], "o-", label="load imbalance (eq. 4.10)")
    est = [f.get("estimate_error") for f in frames]
    ax.plot(idx, [v if v is not None else float("nan") for v in est], "s-", label="cost estimate error")
    vimb = [f.get("virtual_load_imbalance") for f in frames]
    if any(v is not None for v in vimb):
        ax.plot(idx, [v if v is not None else float("nan") for v in vimb], "^-", label="virtual load imbalance")
    ax.set_xlabel("frame")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    ax.set_title("load balance per frame")
    fig.tight_layout()
    balance = os.path.join(outdir, "balance.png")
    fig.savefig(balance, dpi=110)
    plt.close(fig)
    return [timing, balance]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("stats")
    ap.add_argument("outdir")
    ap.add_argument("--title", default="")
    args = ap.parse_args()
    with open(args.stats) as f:
        stats = json.load(f)
    os.makedirs(args.outdir, exist_ok=True)
    written = charts(stats, args.outdir, args.title)
    print(summary(stats))
    for w in written:
        print(f"chart      {w}")


if __name__ == "__main__":
    main()
