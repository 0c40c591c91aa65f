"""Writes docs/benchmarks/peers.md, peers_time_vs_error.png and peers_images.png from
out/peers/results.json (tools/peers/run_peers.py; `run_peers.py --report-only` re-runs this)."""
import json
import os

import numpy as np

ORDER = ["pray-reference", "pray-default", "pray-opencl", "pray-cpu", "vtk-bunyk", "vtk-zsweep", "vtk-pt",
         "pv-pt", "pv-bunyk", "pv-bunyk-1"]
PARAVIEW = ("pv-pt", "pv-bunyk", "pv-bunyk-1")
COMPLETE = 0.95  # least coverage (run_peers.coverage) of an image that shows the whole volume
LABEL = {"pray-reference": "pray reference", "pray-default": "pray (default path)",
         "pray-opencl": "pray opencl (PoCL)",
         "pray-cpu": "pray cpu", "vtk-bunyk": "VTK Bunyk ray cast", "vtk-zsweep": "VTK ZSweep",
         "vtk-pt": "VTK projected tetra", "pv-pt": "ParaView projected tetra (2 ranks)",
         "pv-bunyk": "ParaView Bunyk (2 ranks)", "pv-bunyk-1": "ParaView Bunyk (1 rank x 2 threads)"}
COLOR = {"pray-reference": "black", "pray-default": "tab:pink", "pray-opencl": "tab:red",
         "pray-cpu": "tab:orange",
         "vtk-bunyk": "tab:blue", "vtk-zsweep": "tab:cyan", "vtk-pt": "tab:green",
         "pv-pt": "tab:purple", "pv-bunyk": "tab:brown", "pv-bunyk-1": "tab:olive"}
MARK = ["o", "s", "^", "D", "v"]


def fmt(v, spec="%.3g"):
    return "n/a" if v is None else spec % v


def rel(path, docs):
    return os.path.relpath(path, docs)


def write(results_path, docs):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt

    data = json.load(open(results_path))
    meta, rows = data["meta"], data["results"]
    os.makedirs(docs, exist_ok=True)
    datasets = list(dict.fromkeys(r["dataset"] for r in rows))
    sizes = sorted({r["size"] for r in rows})
    big = max(sizes)

    def get(ds, size, name):
        for r in rows:
            if r["dataset"] == ds and r["size"] == size and r["renderer"] == name:
                return r
        return None

    def primary(ds, size):
        """pray's row the peers are judged against: its default path (pray opencl in
        results from before the default was raced)."""
        return get(ds, size, "pray-default") or get(ds, size, "pray-opencl")

    # -- chart: time per frame vs error ----------------------------------------------------
    fig, ax = plt.subplots(figsize=(8, 5.5))
    for di, ds in enumerate(datasets):
        for size in sizes:
            for name in ORDER[1:]:
                r = get(ds, size, name)
                if not r or r.get("time_s") is None or r.get("rmse") is None:
                    continue
                ax.scatter(r["time_s"], max(r["rmse"], 1e-6), c=COLOR[name],
                           marker=MARK[di % len(MARK)], s=60 if size == big else 25,
                           alpha=1.0 if size == big else 0.5,
                           edgecolors="black" if size == big else "none",
                           label="%s" % LABEL[name])
    handles, labels = ax.get_legend_handles_labels()
    seen = {}
    for h, l in zip(handles, labels):
        seen.setdefault(l, h)
    leg1 = ax.legend(seen.values(), seen.keys(), loc="upper left", fontsize=8)
    ax.add_artist(leg1)
    from matplotlib.lines import Line2D
    dsh = [Line2D([], [], marker=MARK[i % len(MARK)], color="grey", ls="", label=d)
           for i, d in enumerate(datasets)]
    ax.legend(handles=dsh, loc="lower right", fontsize=8, title="large/black edge = %d^2" % big)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("time per frame [s] (median of repeats after a warm-up)")
    ax.set_ylabel("RMSE vs pray reference (RGB over black)")
    ax.set_title("pray vs VTK / ParaView, %s, %d cores" % (meta.get("cpu", "?"), meta.get("cores", 0)),
                 fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    chart = os.path.join(docs, "peers_time_vs_error.png")
    fig.savefig(chart, dpi=110)
    plt.close(fig)

    # -- image strip at the largest size ------------------------------------------------------
    cols = [n for n in ORDER if any(get(ds, big, n) and get(ds, big, n).get("png")
                                    for ds in datasets)]
    fig, axes = plt.subplots(len(datasets), len(cols), figsize=(2.2 * len(cols),
                                                              2.4 * len(datasets)),
                             squeeze=False)
    for i, ds in enumerate(datasets):
        for j, name in enumerate(cols):
            axx = axes[i][j]
            axx.axis("off")
            r = get(ds, big, name)
            size = big
            if not r or not r.get("png"):
                r = get(ds, min(sizes), name)  # e.g. ZSweep, measured at the small size only
                size = min(sizes)
            if r and r.get("png") and os.path.exists(r["png"]):
                axx.imshow(mpimg.imread(r["png"]))
                t = "%s\n%s %d^2" % (LABEL[name], ds, size)
                if name != "pray-reference":
                    t += "\nRMSE %.4f, seams %d, coverage %.2f" % (
                        r.get("rmse", float("nan")), r.get("seam_pixels", -1),
                        r.get("coverage", float("nan")))
                axx.set_title(t, fontsize=6)
            elif r and r.get("error"):
                axx.text(0.5, 0.5, "%s\nfailed:\n%s" % (LABEL[name], r["error"][:60]),
                         ha="center", va="center", fontsize=5, wrap=True)
    fig.tight_layout()
    strip = os.path.join(docs, "peers_images.png")
    fig.savefig(strip, dpi=120)
    plt.close(fig)

    # -- seam crops -----------------------------------------------------------------------
    crops = [(r["dataset"], r["size"], r["renderer"], r["seam_crop"], r["seam_pixels"])
             for r in rows if r.get("seam_crop") and os.path.exists(r["seam_crop"])
             and r["renderer"] != "pray-reference"]
    crops.sort(key=lambda c: -c[4])
    crops = crops[:8]
    crop_png = None
    if crops:
        fig, axes = plt.subplots(1, len(crops), figsize=(2.6 * len(crops), 1.8), squeeze=False)
        for axx, (ds, size, name, path, n) in zip(axes[0], crops):
            axx.imshow(mpimg.imread(path))
            axx.set_title("%s %s %d^2: %d seam px\n(left: renderer, right: reference)"
                          % (LABEL[name], ds, size, n), fontsize=5)
            axx.axis("off")
        fig.tight_layout()
        crop_png = os.path.join(docs, "peers_seams.png")
        fig.savefig(crop_png, dpi=130)
        plt.close(fig)

    # -- markdown ---------------------------------------------------------------------------
    L = []
    L.append("# pray side by side with VTK and ParaView")
    L.append("")
    L.append("Measured %s on **%s** (%s cores), %s; %s; VTK %s (ParaView's, python3-paraview); "
             "%s." % (meta.get("date", "?"), meta.get("cpu", "?"), meta.get("cores", "?"),
                      meta.get("pray", "?"), " ".join(meta.get("paraview") or []),
                      next((r.get("vtk") for r in rows if r.get("vtk")), "?"),
                      meta.get("mesa") or "Mesa llvmpipe"))
    L.append("All numbers below come from **one run** of `tools/peers/run.sh` on this machine "
             "(`out/peers/results.json`); ratios compare renderers measured in that run.")
    L.append("")
    L.append("![time vs error](peers_time_vs_error.png)")
    L.append("")
    small = min(sizes)
    L.append("## Targets: pray's default path >= 8x VTK's Bunyk at %d^2 and >= 2x "
             "the best ParaView mapper at %d^2" % (small, big))
    L.append("")
    L.append("| dataset | tets | pray path | pray s/frame %d^2 | VTK Bunyk s/frame | Bunyk / pray "
             "(target >= 8) | pray s/frame %d^2 | best ParaView mapper | ParaView s/frame "
             "| ParaView / pray (target >= 2) | pray RMSE | Bunyk RMSE | best-PV RMSE "
             "| pray lost rays | VTK PT / pray (no target) |" % (small, big))
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for ds in datasets:
        ps, pb = primary(ds, small), primary(ds, big)
        b = get(ds, small, "vtk-bunyk")
        pvs = [get(ds, big, n) for n in PARAVIEW]
        # the fastest ParaView run whose image shows the whole volume (an older results.json
        # without coverage counts every run)
        pvs = [r for r in pvs if r and r.get("time_s") and r.get("coverage", 1.0) >= COMPLETE]
        best = min(pvs, key=lambda r: r["time_s"]) if pvs else None
        if not pb or not pb.get("time_s") or not ps or not ps.get("time_s"):
            continue
        rb = b["time_s"] / ps["time_s"] if b and b.get("time_s") else None
        rp = best["time_s"] / pb["time_s"] if best else None

        def mark(v, target):
            return "n/a" if v is None else ("%.1fx %s" % (v, "met" if v >= target else "**missed**"))
        pt = get(ds, big, "vtk-pt")
        rpt = pt["time_s"] / pb["time_s"] if pt and pt.get("time_s") else None
        L.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            ds, pb.get("tets"), pb.get("path") or pb["renderer"][5:], fmt(ps.get("time_s")),
            fmt(b.get("time_s") if b else None), mark(rb, 8), fmt(pb.get("time_s")),
            LABEL[best["renderer"]] if best else "n/a", fmt(best.get("time_s") if best else None),
            mark(rp, 2), fmt(pb.get("rmse"), "%.2g"), fmt(b.get("rmse") if b else None, "%.2g"),
            fmt(best.get("rmse") if best else None, "%.2g"), pb.get("lost_rays"),
            fmt(rpt, "%.2fx")))
    L.append("")
    L.append("\"Best ParaView mapper\" is the fastest ParaView run (projected tetra on 2 ranks, "
             "Bunyk on 2 ranks or on 1 rank x 2 threads) whose image shows the whole volume: "
             "coverage >= %.2f, the fraction of the reference's footprint where it has at least "
             "half the reference's luminance. Runs with a lower coverage are in the table below "
             "with it, and not counted (ParaView's Bunyk under 2 ranks composites a picture "
             "with much of the volume missing)." % COMPLETE)
    for ds in datasets:
        pv_all = [get(ds, big, n) for n in PARAVIEW]
        pv_all = [r for r in pv_all if r and r.get("time_s")]
        fastest = min(pv_all, key=lambda r: r["time_s"]) if pv_all else None
        p = primary(ds, big)
        if fastest and fastest.get("coverage", 1.0) < COMPLETE and p and p.get("time_s"):
            L.append("")
            L.append("- %s: the fastest ParaView run, %s at %s s, has coverage %.2f (RMSE %s): "
                     "it would make ParaView / pray %.1fx." % (
                         ds, LABEL[fastest["renderer"]], fmt(fastest["time_s"]),
                         fastest["coverage"], fmt(fastest.get("rmse"), "%.2g"),
                         fastest["time_s"] / p["time_s"]))
    L.append("")
    L.append("## All measurements")
    L.append("")
    L.append("Time: median wall time of the render call over the repeats after one warm-up "
             "frame (load excluded, reported apart). x pray = this renderer's time / pray's "
             "default path's. RMSE and max: RGB composited over black, [0, 1], against pray's "
             "reference backend (8-bit rounding alone gives RMSE ~%s). Seams: dark-seam pixels "
             "(see Method). Msteps/s: pray's own counter; for peers, pray-reference's ray-tet "
             "steps for the same view divided by the peer's time (equivalent work rate)."
             % fmt(next((r.get("rmse_8bit_floor") for r in rows), None), "%.1g"))
    L.append("")
    L.append("| dataset | size | renderer | threads | s/frame | x pray | warm-up s | load s "
             "| Msteps/s | RMSE | max | seams | coverage | lost rays | note |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for ds in datasets:
        for size in sizes:
            p = primary(ds, size)
            for name in ORDER:
                r = get(ds, size, name)
                if not r:
                    continue
                ratio = (r["time_s"] / p["time_s"] if p and p.get("time_s") and r.get("time_s")
                         and name != "pray-reference" else None)
                sps = r.get("steps_per_s") or r.get("equiv_steps_per_s")
                note = r.get("error") or r.get("note") or ""
                if r.get("warnings"):
                    note += " %d warnings, e.g. `%s`" % (r["warnings"],
                                                         r["warning_sample"].replace("|", "/"))
                if r.get("x_retries"):
                    note += " (X connection retried %d x)" % r["x_retries"]
                L.append("| %s | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |"
                         % (ds, size, LABEL[name], r.get("threads", ""),
                            fmt(r.get("time_s")), fmt(ratio, "%.1f"),
                            fmt(r.get("warmup_s")), fmt(r.get("load_s"), "%.2f"),
                            fmt(sps / 1e6 if sps else None, "%.3g"),
                            fmt(r.get("rmse"), "%.2g"), fmt(r.get("max_abs"), "%.2f"),
                            r.get("seam_pixels", "n/a"), fmt(r.get("coverage"), "%.2f"),
                            r.get("lost_rays") if r.get("lost_rays") is not None else "n/a",
                            note.strip()))
    L.append("")
    L.append("## Images (%d^2)" % big)
    L.append("")
    L.append("![images side by side](peers_images.png)")
    L.append("")
    if crop_png:
        L.append("Worst 64 x 64 windows of dark-seam pixels (renderer left, reference right, "
                 "4x enlarged):")
        L.append("")
        L.append("![seams](peers_seams.png)")
        L.append("")
    L.append(open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "peers_notes.md"))
             .read().strip())
    L.append("")
    L.append("## Exact commands")
    L.append("")
    L.append("The whole run: `tools/peers/run.sh` (= `/usr/bin/python3 tools/peers/run_peers.py "
             "%s`). One render of each kind (the first dataset and size):" %
             " ".join("--%s %s" % (k.replace("_", "-"), v) for k, v in
                      sorted(meta.get("args", {}).items())
                      if k in ("datasets", "sizes", "repeats", "rotate", "tf", "density",
                               "threads")))
    L.append("")
    L.append("```")
    for k, v in meta.get("commands", {}).items():
        L.append("# %s" % k)
        L.append(v.replace(os.path.dirname(os.path.dirname(os.path.dirname(
            os.path.abspath(__file__)))) + "/", ""))
    L.append("```")
    L.append("")
    for run in meta.get("appended_runs", []):
        args = run.get("args", {})
        L.append("Appended run `--append --label %s` (`--datasets %s --sizes %s --rotate %s "
                 "--renderers %s`), %s:" % (args.get("label"), args.get("datasets"),
                                            args.get("sizes"), args.get("rotate"),
                                            args.get("renderers"), run.get("date")))
        L.append("")
        L.append("```")
        for k, v in run.get("commands", {}).items():
            L.append("# %s" % k)
            L.append(v.replace(os.path.dirname(os.path.dirname(os.path.dirname(
                os.path.abspath(__file__)))) + "/", ""))
        L.append("```")
        L.append("")
    with open(os.path.join(docs, "peers.md"), "w") as f:
        f.write("\n".join(L) + "\n")
    print("report: wrote %s, %s, %s" % (os.path.join(docs, "peers.md"), chart, strip))
