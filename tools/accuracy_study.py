#!/usr/bin/env python3
"""Accuracy against speed: every integrator x precision x traversal method.

    /usr/bin/python3 tools/accuracy_study.py [--pray build/pray] [--out docs/benchmarks/accuracy]
        [--rounds 2] [--quick] [--scenes 'cube:32 perspective,...' --merge]

(Debian's python, whose matplotlib tools/setup.sh installs: $PRAY_PYTHON there.)

For each scene (a transfer function each) and image size, renders with the
reference backend (the ground truth) and with --backend (default auto, the
CLI's default: the path pray races and caches for each method on this
machine, named in every row; opencl or cpu to time one backend) in every method, and records RMSE and max error against the reference, the time per
frame and steps/second: the median over --rounds rounds (every method once per
round, so that a load burst of the shared machine hits one round of many
methods, not all frames of one) of frames 1..3 of a fixed view.  Writes a
Pareto chart per scene (pareto_<scene>.png: RMSE and max error against the
time), the error-vs-tet-count chart of
a refined cube (refinement.png), results.json and results.md (tables and the
targets, checked: the default on the Pareto front, its time against the fastest).

The study's medians move single points by 10-30% on a shared machine, more
than the 1.2x target resolves, so the targets' time ratio is measured again
side by side (targets.md, targets.json): auto against the fastest methods of
each cell (those within 1.3x of the study's fastest time, at most 3, the
fastest of them side by side), all interleaved process by process, the
first frame of each process dropped, with PoCL's default workers (what the study and a user run)
and with one worker (where copies of one binary agree within 1-2%,
tools/ab.py); the verdict on the 20th percentile.

    tools/accuracy_study.py --targets-only [--target-repeats 8]

re-measures only that, for the methods of an earlier results.json.
"""
import json
import os
import statistics
import sys
import tempfile

from praytools import ROOT
from praytools.machine import cpu_model
from praytools.runs import chosen_path, compare, low_stats, render_times
from praytools.cli import study_parser
from praytools.runs import render as run  # one render, its stats JSON


INTEGRATORS = ["constant", "linear:2", "linear:4", "linear:8", "preintegrated:64", "preintegrated:256",
               "exact", "auto"]


def pareto(points):
    """Indices of the points not dominated in (time, rmse)."""
    front = []
    for i, p in enumerate(points):
        if not any(q["ms"] <= p["ms"] and q["rmse"] <= p["rmse"] and (q["ms"] < p["ms"] or q["rmse"] < p["rmse"])
                   for q in points):
            front.append(i)
    return front


# A perspective view: ParaView's reset camera (view angle 30) for the mesh,
# looking down -z at it (the view axis through vertices and edges of the
# cube's dyadic grid).
PERSPECTIVE = ["--camera-view-angle", "30"]


def scene_list():
    """(name, source flag, source, transfer function, density, view) of every
    scene; the view is --rotate's angles or, for a perspective scene, the
    camera options."""
    scenes = [("cube:32", "--scene", "cube:32", "rainbow", 1.0, "0,30,0"),
              ("shell:32", "--scene", "shell:32", "bands", 1.0, "20,40,0"),
              ("post:32", "--scene", "post:32", "fire", 2.0, "60,30,0"),
              ("cube:32 perspective", "--scene", "cube:32", "rainbow", 1.0, PERSPECTIVE),
              ("post:32 perspective", "--scene", "post:32", "fire", 2.0, PERSPECTIVE)]
    part = os.path.join(ROOT, "out", "datasets", "bracket-small.vtk")
    if os.path.exists(part):
        scenes.append(("bracket (TetGen/Gmsh part)", "--mesh", part, "rainbow", 4.0, "20,30,0"))
    return scenes


def scene_options(scene, size):
    """The render options of a scene (scene_list's tuple) at one size."""
    _, flag, src, tf, density, view = scene
    camera = list(view) if isinstance(view, list) else ["--rotate", view]
    return [flag, src, "--size", str(size), "--tf", tf, "--density", str(density)] + camera


def chart_name(name, size):
    """pareto_<scene>_<size>.png: the scene's first word without ':', and
    '_persp' for a perspective view."""
    return (f"pareto_{name.split()[0].replace(':', '')}{'_persp' if 'perspective' in name else ''}"
            f"_{size}.png")


def select_scenes(scenes, wanted):
    """The scenes named in --scenes (comma-separated names), all when empty."""
    if not wanted:
        return scenes
    names = [w.strip() for w in wanted.split(",") if w.strip()]
    unknown = [n for n in names if n not in {s[0] for s in scenes}]
    if unknown:
        sys.exit(f"accuracy_study.py: --scenes: no scene {unknown[0]!r} (scenes: "
                 + ", ".join(s[0] for s in scenes) + ")")
    return [s for s in scenes if s[0] in names]


def default_and_fastest(pts):
    """The default method's point (auto, float, watertight) and the fastest point of one cell."""
    default = next(p for p in pts if p["integrator"] == "auto" and p["precision"] == "float"
                   and p["traversal"] == "watertight")
    return default, min(pts, key=lambda p: p["ms"])


def fastest_candidates(pts, auto, margin=1.3, most=3):
    """The methods other than auto whose study time is within `margin` of the
    cell's fastest (auto included in that minimum), at most `most`, fastest
    first; at least the fastest other method.  The study's medians move single
    points by 10-30%, so the side-by-side timing decides among them."""
    others = sorted((p for p in pts if p is not auto), key=lambda p: p["ms"])
    floor = min(auto["ms"], others[0]["ms"])
    return [p for p in others if p["ms"] <= margin * floor][:most] or others[:1]


AS_ACCURATE_BEGIN, AS_ACCURATE_END = "<!-- as-accurate -->", "<!-- /as-accurate -->"


def as_accurate_section(results, names, sizes):
    """The targets' measure: auto against the fastest method that meets the
    same per-pixel error (max error at most auto's, no lost ray), by the
    study's medians.  Markdown lines between markers (--as-accurate
    rewrites them in place)."""
    md = [AS_ACCURATE_BEGIN, "## Against the fastest method as accurate", "",
          "auto (float, watertight) against the fastest other method whose max pixel error is at most "
          "auto's and which loses no ray; the study's medians.", "",
          "| scene | size | auto ms | auto max error | fastest as accurate | its ms | its max error | auto / it |",
          "|---|---|---|---|---|---|---|---|"]
    for name in names:
        for size in sizes:
            pts = [r for r in results if r["scene"] == name and r["size"] == size]
            if not pts:
                continue
            auto, _ = default_and_fastest(pts)
            ok = [p for p in pts if p is not auto and p["max_abs"] <= auto["max_abs"] and p["lost_rays"] == 0]
            if not ok:
                md.append(f"| {name} | {size} | {auto['ms']:.0f} | {auto['max_abs']:.1e} | none | | | |")
                continue
            f = min(ok, key=lambda p: p["ms"])
            md.append(f"| {name} | {size} | {auto['ms']:.0f} | {auto['max_abs']:.1e} | {method_name(f)} | "
                      f"{f['ms']:.0f} | {f['max_abs']:.1e} | {auto['ms'] / f['ms']:.2f} |")
    return md + ["", AS_ACCURATE_END, ""]


def method_name(p):
    return " ".join([p["integrator"], p["precision"], p["traversal"]])


def method_options(p):
    return ["--integrator", p["integrator"], "--precision", p["precision"], "--traversal", p["traversal"]]


def worker_label(workers):
    if workers == 0:
        return f"PoCL's default workers ({os.cpu_count()} cores)"
    return "one PoCL worker" if workers == 1 else f"{workers} PoCL workers"


def write_targets(args, scenes, results, kept_rows=()):
    """auto / the fastest other method of each cell, timed side by side (the
    module's docstring) with each --target-workers setting: auto and the
    study's few fastest other methods (fastest_candidates) interleaved, the
    fastest of them by the 20th percentile; targets.json and targets.md in
    --out."""
    workers = [int(w) for w in args.target_workers.split() if w.isdigit()]
    if not workers or len(workers) != len(args.target_workers.split()):
        sys.exit(f"accuracy_study.py: --target-workers: worker counts >= 0, got '{args.target_workers}'")
    rows = []
    for scene in scenes:
        name = scene[0]
        for size in sorted({r["size"] for r in results if r["scene"] == name}):
            pts = [r for r in results if r["scene"] == name and r["size"] == size]
            auto, fast = default_and_fastest(pts)
            candidates = fastest_candidates(pts, auto)
            base = scene_options(scene, size) + ["--backend", args.backend]
            methods = {"auto": auto}
            methods.update((method_name(p), p) for p in candidates)
            row = {"scene": name, "size": size, "candidates": [method_name(p) for p in candidates],
                   "study_fastest": method_name(fast), "study_ratio": auto["ms"] / fast["ms"],
                   "auto_rmse": auto["rmse"], "auto_max": auto["max_abs"], "auto_path": auto.get("path"),
                   "timed": {}}
            for w in workers:
                env = dict(os.environ)
                env.pop("POCL_MAX_PTHREAD_COUNT", None)  # 0: PoCL's own choice
                if w > 0:
                    env["POCL_MAX_PTHREAD_COUNT"] = str(w)
                times = {k: [] for k in methods}
                for _ in range(max(1, args.target_repeats)):
                    for k, p in methods.items():  # interleaved, process by process
                        times[k] += render_times(args.pray, base + method_options(p),
                                                 max(2, args.target_frames), env)
                stat = {k: low_stats(v) for k, v in times.items()}
                best = min((k for k in methods if k != "auto"), key=lambda k: stat[k][1])
                ratio = [x / y for x, y in zip(stat["auto"], stat[best])]
                row["timed"][str(w)] = {"fastest": best, "auto_ms": stat["auto"], "fastest_ms": stat[best],
                                        "candidates_ms": {k: stat[k] for k in methods if k != "auto"},
                                        "ratio_min": ratio[0], "ratio_p20": ratio[1], "ratio_median": ratio[2],
                                        "fastest_rmse": methods[best]["rmse"],
                                        "fastest_max": methods[best]["max_abs"],
                                        "fastest_path": methods[best].get("path"), "frames": len(times["auto"])}
                print(f"{name} {size}, {worker_label(w)}: auto / {best} = {ratio[0]:.2f} (min) "
                      f"{ratio[1]:.2f} (p20) {ratio[2]:.2f} (median); candidates "
                      + ", ".join(f"{k} {stat[k][1]:.0f} ms" for k in methods), flush=True)
            rows.append(row)
    order = [s[0] for s in scene_list()]
    rows = sorted(list(kept_rows) + rows, key=lambda r: (order.index(r["scene"]) if r["scene"] in order
                                                          else len(order), r["size"]))
    with open(os.path.join(args.out, "targets.json"), "w") as f:
        json.dump(rows, f, indent=1)
    md = ["# Targets: auto's time against the fastest method, side by side", "",
          f"{args.backend} backend, {cpu_model()}, {os.cpu_count()} cores.  auto (float, watertight, tolerance 1e-3) and the "
          "cell's fastest other methods in results.json (those within 1.3x of the study's fastest time, at most 3: "
          "the study's medians move single points by 10-30%) interleaved process by process, "
          f"{max(1, args.target_repeats)} processes x {max(2, args.target_frames) - 1} timed frames each "
          "(times_ms.render, the first frame of each process dropped), with "
          + " and with ".join(worker_label(w) for w in workers) +
          "; the fastest is the candidate with the lowest 20th percentile.  PoCL's default is what the study and a "
          "user run; one worker is the steadier measure "
          "(two copies of one binary agree within 1-2% there, ~10% with two workers; docs/benchmarks/throughput/NOTES.md).  "
          "The target: auto within 1.2x of the fastest method, judged on the 20th percentile.  Errors against the "
          "reference from results.json (max: the largest pixel error; auto's tolerance bounds each piece, "
          "docs/accuracy.md).  Generated by `tools/accuracy_study.py --targets-only`.", ""]
    for w in workers:
        md += [f"## {worker_label(w)}", "",
               "| scene | size | fastest | candidates | auto ms (p20) | fastest ms (p20) | auto / fastest: min | p20 "
               "| median | study's medians | within 1.2x | auto RMSE | auto max | fastest RMSE | fastest max |",
               "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            t = r["timed"][str(w)]
            paths = f" (auto on {r['auto_path']}, it on {t['fastest_path']})" if r.get("auto_path") else ""
            md.append(f"| {r['scene']} | {r['size']} | {t['fastest']}{paths} | {len(r['candidates'])} | "
                      f"{t['auto_ms'][1]:.0f} | {t['fastest_ms'][1]:.0f} | {t['ratio_min']:.2f} | "
                      f"{t['ratio_p20']:.2f} | {t['ratio_median']:.2f} | {r['study_ratio']:.2f} | "
                      f"{'yes' if t['ratio_p20'] <= 1.2 else 'no'} | {r['auto_rmse']:.1e} | {r['auto_max']:.1e} | "
                      f"{t['fastest_rmse']:.1e} | {t['fastest_max']:.1e} |")
        md.append("")
    with open(os.path.join(args.out, "targets.md"), "w") as f:
        f.write("\n".join(md))
    print("\n".join(md))


def main():
    ap = study_parser(__doc__, "accuracy")
    ap.add_argument("--sizes", default="512 1024")
    ap.add_argument("--rounds", type=int, default=2, help="timing rounds over all methods")
    ap.add_argument("--backend", default="auto", choices=["auto", "opencl", "cpu"],
                    help="the backend timed (default: auto, the CLI's default, raced per method)")
    ap.add_argument("--traversals", default="watertight plane", help="exit tests timed")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--targets-only", action="store_true",
                    help="only the side-by-side timing of the targets, for the methods of --out's results.json")
    ap.add_argument("--target-repeats", type=int, default=8, help="processes per method and cell (side by side)")
    ap.add_argument("--target-frames", type=int, default=5, help="frames per process (the first dropped)")
    ap.add_argument("--target-workers", default=None,
                    help="PoCL worker settings timed (POCL_MAX_PTHREAD_COUNT; 0: PoCL's default); "
                         "default '0 1' with --backend opencl, else '0'")
    ap.add_argument("--as-accurate", action="store_true",
                    help="only rewrite results.md's comparison with the fastest method as accurate as auto, "
                         "from --out's results.json")
    ap.add_argument("--scenes", default="", help="comma-separated scene names to run (default: all)")
    ap.add_argument("--merge", action="store_true",
                    help="keep the other scenes' rows of --out's results.json and targets.json "
                         "(with --scenes: rerun some cells, report all)")
    args = ap.parse_args()
    if args.target_workers is None:
        args.target_workers = "0 1" if args.backend == "opencl" else "0"
    os.makedirs(args.out, exist_ok=True)
    all_scenes = scene_list()
    scenes = select_scenes(all_scenes, args.scenes)
    kept, kept_targets = [], []
    if args.merge:
        names = {s[0] for s in scenes}
        for file, rows in (("results.json", kept), ("targets.json", kept_targets)):
            path = os.path.join(args.out, file)
            if os.path.exists(path):
                with open(path) as f:
                    rows += [r for r in json.load(f) if r["scene"] not in names]
    if args.as_accurate:  # rewrite that section of results.md from results.json
        with open(os.path.join(args.out, "results.json")) as f:
            results = json.load(f)
        names = [s[0] for s in all_scenes if any(r["scene"] == s[0] for r in results)]
        section = "\n".join(as_accurate_section(results, names, sorted({r["size"] for r in results})))
        path = os.path.join(args.out, "results.md")
        old = open(path).read()
        if AS_ACCURATE_BEGIN in old:
            head, rest = old.split(AS_ACCURATE_BEGIN, 1)
            new = head + section + rest.split(AS_ACCURATE_END, 1)[1].lstrip("\n")
        else:
            at = old.find("## Error against tet count")
            new = old[:at] + section + "\n" + old[at:] if at >= 0 else old + section
        with open(path, "w") as f:
            f.write(new)
        print(section)
        return
    if args.targets_only:
        with open(os.path.join(args.out, "results.json")) as f:
            results = json.load(f)
        write_targets(args, scenes, results, kept_targets)
        return
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sizes = [int(s) for s in args.sizes.split()]
    methods = [(i, p, t) for i in INTEGRATORS for p in ["float", "double"] for t in args.traversals.split()]
    if args.quick:
        scenes, sizes = scenes[:1], [128]
        methods = [(i, "float", "watertight") for i in ["constant", "exact", "auto"]] + [("auto", "float", "plane")]
    results = []
    commands = []
    with tempfile.TemporaryDirectory() as d:
        for scene in scenes:
            name = scene[0]
            for size in sizes:
                base = scene_options(scene, size)
                ref = os.path.join(d, "ref.exr")
                run(args.pray, base + ["--backend", "reference", "--out", ref])
                commands.append("pray render " + " ".join(base + ["--backend", "reference"]))
                timed = {}  # method -> frames 1..3 of every round
                for rnd in range(max(1, args.rounds)):
                    for integ, prec, trav in methods:
                        # frames 0..3 at the same view: frame 0 writes the image (first
                        # round only), 1..3 are timed
                        cmd = base + ["--backend", args.backend, "--integrator", integ, "--precision", prec,
                                      "--traversal", trav, "--frames", "4", "--stride", "0"]
                        if rnd == 0:
                            cmd += ["--out", os.path.join(d, "m_%04d.exr")]
                        s = run(args.pray, cmd)
                        timed.setdefault((integ, prec, trav), []).extend(s["frames"][1:])
                        if rnd > 0:
                            continue
                        commands.append("pray render " + " ".join(cmd))
                        c = compare(args.pray, os.path.join(d, "m_0000.exr"), ref)
                        fr = s["frames"][1:]
                        results.append({"scene": name, "size": size, "integrator": integ,
                                        "precision": prec, "traversal": trav,
                                        # null: the image holds NaN (a defect, charted off the top)
                                        "rmse": max(c["rmse"] if c["rmse"] is not None else 1e3, 1e-9),
                                        "max_abs": c["max_abs"] if c["max_abs"] is not None else 1e3,
                                        "lost_rays": fr[0]["lost_rays"], "rays": fr[0]["rays"],
                                        "path": chosen_path(s)})
                for r in results:
                    if r["scene"] == name and r["size"] == size:
                        fr = timed[(r["integrator"], r["precision"], r["traversal"])]
                        r["ms"] = statistics.median(f["times_ms"]["render"] for f in fr)
                        r["msteps_per_s"] = statistics.median(f["steps"] / f["times_ms"]["render"] / 1e3
                                                              for f in fr)
                        r["frames_timed"] = len(fr)
    results = kept + results
    with open(os.path.join(args.out, "results.json"), "w") as f:
        json.dump(results, f, indent=1)
    scenes_run = scenes
    scenes = [s for s in all_scenes if any(r["scene"] == s[0] for r in results)]
    sizes = sorted({r["size"] for r in results})

    md = ["# Accuracy against speed", "",
          f"{args.backend} backend, {cpu_model()}, {os.cpu_count()} cores, traversals {args.traversals}; time = median render time of frames 1-3 at a fixed view "
          f"over {max(1, args.rounds)} rounds of all methods; "
          "errors against the reference backend (premultiplied RGBA).  Generated by `tools/accuracy_study.py`.", ""]
    targets = []
    for name, *_ in scenes:
        for size in sizes:
            pts = [r for r in results if r["scene"] == name and r["size"] == size]
            if not pts:
                continue
            front = pareto(pts)
            # RMSE (the front's measure) and max error against the time, one panel each
            fig, axes = plt.subplots(1, 2, figsize=(13, 5))
            for ax, key, what in ((axes[0], "rmse", "RMSE"), (axes[1], "max_abs", "max error")):
                for i, p in enumerate(pts):
                    mark = "o" if p["traversal"] == "watertight" else "x"
                    color = "C0" if p["precision"] == "float" else "C1"
                    y = max(p[key], 1e-9)
                    ax.scatter(p["ms"], y, marker=mark, color=color, s=40 if i in front else 18,
                               edgecolors="k" if i in front and mark == "o" else None)
                    label = (p["integrator"] + ("" if p["precision"] == "float" else " d") +
                             ("" if p["traversal"] == "watertight" else " plane"))
                    ax.annotate(label, (p["ms"], y), fontsize=6, xytext=(3, 2), textcoords="offset points")
                fx = sorted((pts[i]["ms"], max(pts[i][key], 1e-9)) for i in front)
                ax.plot([x for x, _ in fx], [y for _, y in fx], "k--", lw=0.8,
                        label="Pareto front (time, RMSE)")
                ax.set_xscale("log")
                ax.set_yscale("log")
                ax.set_xlabel("ms per frame (render, 2 cores)")
                ax.set_ylabel(what + " against the reference")
                ax.legend(fontsize=7)
            fig.suptitle(f"{name}, {size}^2 (o watertight, x plane; blue float, orange double)")
            fig.tight_layout()
            png = chart_name(name, size)
            fig.savefig(os.path.join(args.out, png), dpi=110)
            plt.close(fig)
            md += [f"## {name}, {size}^2", "", f"![]({png})", "",
                   "| integrator | precision | traversal | path | ms | Msteps/s | RMSE | max | lost rays | Pareto |",
                   "|---|---|---|---|---|---|---|---|---|---|"]
            for i, p in sorted(enumerate(pts), key=lambda ip: ip[1]["ms"]):
                md.append(f"| {p['integrator']} | {p['precision']} | {p['traversal']} | {p.get('path', '')} | "
                          f"{p['ms']:.0f} | "
                          f"{p['msteps_per_s']:.1f} | {p['rmse']:.2e} | {p['max_abs']:.2e} | {p['lost_rays']} | "
                          f"{'yes' if i in front else ''} |")
            md.append("")
            # The targets: the default on the Pareto front, its time against the fastest's.
            auto, fast = default_and_fastest(pts)
            targets.append((name, size, pts.index(auto) in front, auto["ms"] / fast["ms"], fast["rmse"], auto["rmse"],
                            method_name(fast), auto["lost_rays"]))
    md += ["## Targets", "",
           "| scene | size | default (auto, float, watertight) on the front | auto time / fastest | fastest | fastest RMSE | auto RMSE | default lost rays |",
           "|---|---|---|---|---|---|---|---|"]
    for t in targets:
        md.append(f"| {t[0]} | {t[1]} | {'yes' if t[2] else 'no'} | {t[3]:.2f}x | {t[6]} | {t[4]:.2e} | {t[5]:.2e} | {t[7]} |")
    md.append("")
    md += ["The time ratios above are the study's medians, which a burst of the shared machine moves by "
           "10-30%; auto against the fastest method timed side by side: [targets.md](targets.md).", ""]
    md += as_accurate_section(results, [s[0] for s in scenes], sizes)

    # Error against tet count: cube refined 4 times.
    refine = [8, 16, 32, 64] if not args.quick else [8, 16]
    rows = []
    with tempfile.TemporaryDirectory() as d:
        for n in refine:
            base = ["--scene", f"cube:{n}", "--size", "512" if not args.quick else "128", "--tf", "bands",
                    "--rotate", "10,30,0"]
            ref = os.path.join(d, "r.exr")
            run(args.pray, base + ["--backend", "reference", "--out", ref])
            for integ in ["constant", "linear:4", "preintegrated:256", "auto", "exact"]:
                s = run(args.pray, base + ["--backend", args.backend, "--integrator", integ, "--out", os.path.join(d, "m.exr")])
                c = compare(args.pray, os.path.join(d, "m.exr"), ref)
                rows.append((n, s["mesh"]["tets"], integ, c["rmse"], s["frames"][0]["times_ms"]["render"]))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for integ in ["constant", "linear:4", "preintegrated:256", "auto", "exact"]:
        r = [x for x in rows if x[2] == integ]
        ax.plot([x[1] for x in r], [max(x[3], 1e-9) for x in r], "o-", label=integ)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("tetrahedra (cube:N, N = 8, 16, 32, 64)")
    ax.set_ylabel("RMSE against the reference")
    ax.set_title("error against mesh refinement (bands transfer function)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "refinement.png"), dpi=110)
    plt.close(fig)
    md += ["## Error against tet count", "", "![](refinement.png)", "",
           "| cube:N | tets | integrator | RMSE | render ms |", "|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]:.2e} | {r[4]:.0f} |")
    md += ["", "## Commands (one per measured point)", "", "```"] + commands[:40] + ["...", "```", ""]
    with open(os.path.join(args.out, "results.md"), "w") as f:
        f.write("\n".join(md))
    print("\n".join(md[:20]))
    print("\n".join(l for l in md if l.startswith("| ") and "x |" in l))
    if not args.quick:
        write_targets(args, scenes_run, results, kept_targets)


if __name__ == "__main__":
    main()
