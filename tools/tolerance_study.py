#!/usr/bin/env python3
"""The per-pixel tolerance against speed (docs/accuracy.md, "The per-pixel tolerance").

    /usr/bin/python3 tools/tolerance_study.py [--pray build/pray] [--out docs/benchmarks/accuracy]
        [--size 256] [--repeats 4] [--frames 4] [--backend auto] [--variant ray]

For each scene, renders the reference (the ground truth) and, on --backend,
every integrator in float with the watertight walk, plus `--tolerance E`
alone (the one knob: auto, the precision and cut-off it picks) for E = 1e-2,
1e-3, 1e-4.  Records each method's max pixel error (premultiplied RGBA, the
largest over the image) against the reference and its render time: the
methods interleaved process by process, --repeats processes of --frames
frames each, the first frame of each process dropped, the 20th percentile
(tools/ab.py's low_stats).  For each E: whether auto's max error is within E,
the fastest method whose max error is within E too (auto's own E point
included), and auto's time over that method's.  Writes tolerance.json,
tolerance.md and one chart per scene, tolerance_<scene>.png: time against max
pixel error, the Pareto front drawn, the three E points of the default
marked.
"""
import json
import os
import sys
import tempfile

from praytools.machine import cpu_model
from praytools.runs import chosen_path, compare, low_stats, render_times
from praytools.cli import study_parser
from praytools.runs import render as run


SCENES = [("cube:32 rainbow", ["--scene", "cube:32", "--tf", "rainbow", "--rotate", "0,30,0"]),
          ("shell:32 bands", ["--scene", "shell:32", "--tf", "bands", "--rotate", "20,40,0"]),
          ("shell:32 bands x8", ["--scene", "shell:32", "--tf", "bands", "--density", "8",
                                 "--rotate", "20,40,0"]),
          ("post:32 fire", ["--scene", "post:32", "--tf", "fire", "--density", "2", "--rotate", "60,30,0"])]
INTEGRATORS = ["constant", "linear:4", "linear:8", "preintegrated:256", "exact"]
TOLERANCES = [1e-2, 1e-3, 1e-4]


def methods():
    """(label, options) of every method timed."""
    m = [(i, ["--integrator", i, "--precision", "float"]) for i in INTEGRATORS]
    m += [(f"--tolerance {e:g}", ["--tolerance", f"{e:g}"]) for e in TOLERANCES]
    return m


def pareto(points):
    """The points not dominated in (ms, max error)."""
    return [p for p in points
            if not any(q["ms"] <= p["ms"] and q["max_abs"] <= p["max_abs"] and
                       (q["ms"] < p["ms"] or q["max_abs"] < p["max_abs"]) for q in points)]


def main():
    ap = study_parser(__doc__, "accuracy")
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--repeats", type=int, default=4, help="processes per method (interleaved)")
    ap.add_argument("--frames", type=int, default=4, help="frames per process (the first dropped)")
    ap.add_argument("--backend", default="auto", choices=["auto", "opencl", "cpu"],
                    help="default auto: the CLI's default, the path raced and cached per method")
    ap.add_argument("--variant", default="ray", choices=["auto", "lanes", "ray"],
                    help="opencl kernel, the same for every method (default ray: PoCL vectorises the "
                         "lanes kernel only on AVX-512 CPUs, and preintegrated and exact run the one-ray "
                         "kernel whatever is asked)")
    args = ap.parse_args()
    if args.repeats < 1 or args.frames < 2:
        sys.exit("tolerance_study.py: --repeats >= 1 and --frames >= 2")
    os.makedirs(args.out, exist_ok=True)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = []
    with tempfile.TemporaryDirectory() as d:
        for name, opts in SCENES:
            base = opts + ["--size", str(args.size)]
            backend = ["--backend", args.backend] + (["--variant", args.variant] if args.backend == "opencl"
                                                       else [])
            ref = os.path.join(d, "ref.exr")
            run(args.pray, base + ["--backend", "reference", "--out", ref])
            points = []
            for label, m in methods():
                img = os.path.join(d, "m.exr")
                s = run(args.pray, base + backend + ["--out", img] + m)
                frame = s["frames"][0]
                points.append({"scene": name, "method": label, "options": m,
                               "max_abs": compare(args.pray, img, ref)["max_abs"],
                               "bound": frame.get("pixel_error_bound"),
                               "precision": s["config"]["precision"], "cutoff": s["config"]["cutoff"],
                               "lost_rays": frame["lost_rays"], "path": chosen_path(s), "times": []})
            for _ in range(args.repeats):  # interleaved, process by process
                for p in points:
                    p["times"] += render_times(args.pray, base + backend + p["options"],
                                               args.frames, dict(os.environ))
            for p in points:
                p["ms"] = low_stats(p["times"])[1]
                print(f"{name}: {p['method']}: max error {p['max_abs']:.2e}, {p['ms']:.1f} ms (p20)", flush=True)
            rows += points

            fig, ax = plt.subplots(figsize=(7, 4.5))
            front = pareto(points)
            for p in points:
                knob = p["method"].startswith("--tolerance")
                ax.plot(p["ms"], max(p["max_abs"], 1e-8), "s" if knob else "o",
                        color="C3" if knob else "C0", ms=8 if knob else 6)
                ax.annotate(p["method"].replace("--tolerance ", "E="), (p["ms"], max(p["max_abs"], 1e-8)),
                            fontsize=7, xytext=(4, 3), textcoords="offset points")
            f = sorted(front, key=lambda p: p["ms"])
            ax.plot([p["ms"] for p in f], [max(p["max_abs"], 1e-8) for p in f], "--", color="grey", lw=1,
                    label="Pareto front")
            for e in TOLERANCES:
                ax.axhline(e, color="C3", lw=0.5, ls=":")
            ax.set_yscale("log")
            ax.set_xlabel(f"render ms per frame (p20, {' '.join(backend)}, {args.size}^2)")
            ax.set_ylabel("max pixel error against the reference")
            ax.set_title(f"{name}: time against max pixel error (squares: --tolerance E alone)")
            ax.legend(fontsize=8)
            fig.tight_layout()
            fig.savefig(os.path.join(args.out, "tolerance_" + name.replace(":", "").replace(" ", "_") + ".png"),
                        dpi=110)
            plt.close(fig)

    with open(os.path.join(args.out, "tolerance.json"), "w") as f:
        json.dump(rows, f, indent=1)
    md = ["# The per-pixel tolerance against speed", "",
          f"{args.backend} backend" + (f" (--variant {args.variant})" if args.backend == "opencl" else "") +
          f", {args.size}^2, {cpu_model()}, {os.cpu_count()} vCPUs; load average {os.getloadavg()[0]:.1f} at the end.  Max pixel error (premultiplied "
          "RGBA) against the reference backend; time = 20th percentile of times_ms.render over "
          f"{args.repeats} interleaved processes x {args.frames - 1} timed frames.  `--tolerance E` alone is the "
          "one knob (auto; float or double and the cut-off E/10 chosen for E).  Generated by "
          "`tools/tolerance_study.py`.", "",
          "| scene | E | auto's max error | within E | auto's bound (stats) | auto ms | fastest within E | its max "
          "error | its ms | auto / fastest | on the front |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, _ in SCENES:
        pts = [r for r in rows if r["scene"] == name]
        front = pareto(pts)
        for e in TOLERANCES:
            auto = next(p for p in pts if p["method"] == f"--tolerance {e:g}")
            meeting = [p for p in pts if p["max_abs"] <= max(e, auto["max_abs"])]
            fastest = min(meeting, key=lambda p: p["ms"])
            md.append(f"| {name} | {e:g} | {auto['max_abs']:.2e} | {'yes' if auto['max_abs'] <= e else 'NO'} | "
                      f"{auto['bound']:.2e} | {auto['ms']:.1f} | {fastest['method']} | {fastest['max_abs']:.2e} | "
                      f"{fastest['ms']:.1f} | {auto['ms'] / fastest['ms']:.2f} | "
                      f"{'yes' if auto in front else 'no'} |")
    md += ["", "Every method's point:", "", "| scene | method | precision | path | max error | ms (p20) | lost rays |",
           "|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['scene']} | {r['method']} | {r['precision']} | {r.get('path', '')} | {r['max_abs']:.2e} | "
                  f"{r['ms']:.1f} | "
                  f"{r['lost_rays']} |")
    md += ["", "Charts: " + ", ".join(f"![](tolerance_{n.replace(':', '').replace(' ', '_')}.png)"
                                      for n, _ in SCENES), ""]
    with open(os.path.join(args.out, "tolerance.md"), "w") as f:
        f.write("\n".join(md))
    print("\n".join(md))


if __name__ == "__main__":
    main()
