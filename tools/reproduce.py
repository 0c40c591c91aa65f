#!/usr/bin/env python3
"""Reproduces the analogues of the dissertation's Tables 5.2-5.15 and Figures 5.6-5.21 on our
datasets (datasets/generate.py) with pray's own statistics (--stats).  One command:

    /usr/bin/python3 tools/reproduce.py                 # the full study (hours on 2 cores)
    /usr/bin/python3 tools/reproduce.py --quick         # a few minutes: 2 datasets, 512-1024^2
    /usr/bin/python3 tools/reproduce.py --medium        # ~15 min: 5 small datasets, 1024-4096^2
    /usr/bin/python3 tools/reproduce.py --tables-only   # re-tabulate out/reproduce/runs/

--repeats N runs every experiment N times, the experiments interleaved (repeat k of all before
repeat k+1 of any), and tabulates the median over repeats of each frame's numbers.

Every run is `pray render --mesh M --size N --frames F --stride S --stats runs/X.json --quiet`
plus the options of its experiment (--p, --tiles, --assign, --virtual-devices P, or
`mpirun -np R` for real ranks where pray is built with MPI).  The driver tabulates whatever the
stats hold and writes "n/a" where a field is missing or null (a run that failed, or a
statistic a run does not produce: message_bytes without MPI ranks, the cache miss rate).

Outputs: out/reproduce/runs/*.json (raw stats), out/reproduce/tables.md (all tables, also
copied to docs/benchmarks/reproduce_tables.md), docs/benchmarks/reproduce_*.png (charts; each
PNG's caption in docs/benchmarks/reproduce.md gives the command that made it).  The
experiments other than the base runs use --experiment-size (default: the largest size).

Experiments (dissertation analogue -> what is run):
  T5.2   dataset sizes                    pray info
  T5.3   total application time           load + 20 frames, each size
  F5.6   timing breakdown                 times_ms phases, each dataset, largest size
  F5.7   variation of p                   --p 1.5 .. 4.0
  F5.8-10 load-estimation accuracy         estimate_error per frame, --stride 2, 10, 40: the last
                                          frame's costs (2 devices) and the warped estimate
                                          (--virtual-devices 64: the warp runs from 4 devices)
  T5.4   tile cost std-dev vs regular 32  tile_cost_stddev_vs_regular32
  T5.5   decomposition + distribution %   (decomposition + distribution) / total
  T5.6-9 rotation, face projection time   times_ms.rotation, .projection per size
  T5.10  rendering share                  times_ms.render / total: the master's render phase
                                          (its devices' projection and traversal of their
                                          tiles) over the frame; the dissertation's "rendering"
  T5.11  cache miss rate                  n/a (needs hardware counters)
  T5.12  message exchange                 message_bytes / raw_bytes, send / total, and each
                                          rank's split (frames[].ranks: wait, render, encode,
                                          send) of the real-rank runs
  T5.13-14 load imbalance and gain vs plain  load_imbalance (adaptive + makespan) vs
                                          --tiles regular:32 --assign random --projection all
                                          (the traditional caster: every visible face projected
                                          per device), and Makespan against random on the same
                                          adaptive tiles (--assign random)
  T5.15  image merging overhead           times_ms.merge / total
  F5.12-21 overhead and speed-up vs devices  --virtual-devices P (P = 2..64) and real ranks
                                          (R ranks x cores / R devices, unbound)
"""
import argparse
import glob
import json
import os
import shlex
import subprocess
import sys
import time

from praytools import ROOT
from praytools.machine import cpu_family, cpu_name, git_commit

PHASES = ["decomposition", "distribution", "rotation", "projection", "render", "encode", "send",
          "merge", "total"]


def log(msg):
    print("reproduce: " + msg, flush=True)


def mean(values):
    v = [x for x in values if isinstance(x, (int, float))]
    return sum(v) / len(v) if v else None


def fmt(v, spec="%.3g"):
    return "n/a" if v is None else spec % v


def experiments(a):
    """(name, dataset, size, extra pray args, launcher prefix) for every run."""
    sizes = [int(s) for s in a.sizes.split(",")]
    big = a.experiment_size or max(sizes)
    runs = []
    for ds in a.datasets.split(","):
        for n in sizes:
            runs.append(("base", ds, n, [], []))
        plain = ["--tiles", "regular:32", "--assign", "random", "--projection", "all"]
        runs.append(("plain", ds, big, plain, []))
        # Tables 5.13-5.14 on P devices: the plain scheme judged like PRay's virtual runs, and
        # random assignment of PRay's own adaptive tiles
        for P in a.virtual.split(","):
            if P == "64":
                runs.append(("plain64", ds, big, plain + ["--virtual-devices", "64"], []))
                runs.append(("random64", ds, big, ["--assign", "random",
                                                   "--virtual-devices", "64"], []))
        for p in a.p_values.split(","):
            runs.append(("p%s" % p, ds, big, ["--p", p], []))
        for s in (10, 40):
            runs.append(("stride%d" % s, ds, big, ["--stride", str(s)], []))
            # the warped estimate, which pray plans with from 4 devices on
            runs.append(("stride%d_v64" % s, ds, big, ["--stride", str(s), "--virtual-devices",
                                                        "64"], []))
        for P in a.virtual.split(","):
            runs.append(("virtual%s" % P, ds, big, ["--virtual-devices", P], []))
        if a.ranks:
            # the node's cores shared out: R ranks of cores / R devices each, unbound (Open
            # MPI binds 1-2 ranks to a core each, which would leave one rank a core)
            cores = os.cpu_count() or 1
            for R in a.ranks.split(","):
                runs.append(("ranks%s" % R, ds, big, ["--devices", str(max(1, cores // int(R)))],
                             ["mpirun", "-np", R, "--oversubscribe", "--bind-to", "none"]))
    return runs


def run_all(a, out):
    os.makedirs(os.path.join(out, "runs"), exist_ok=True)
    pray = os.path.join(ROOT, "build", "pray")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               POCL_CACHE_DIR=os.path.join(ROOT, "build", "pocl-cache"))
    index = {}
    for k, (name, ds, n, extra, launcher) in [(k, e) for k in range(a.repeats)
                                              for e in experiments(a)]:
        mesh = ds if ds.startswith("scene:") else os.path.join(ROOT, "out", "datasets",
                                                                ds + ".vtk")
        tag = "%s_%d_%s" % (ds.replace(":", "-"), n, name)
        stats = os.path.join(out, "runs", tag + ("_r%d" % k if k else "") + ".json")
        src = ["--scene", ds[6:]] if ds.startswith("scene:") else ["--mesh", mesh]
        stride = [] if "--stride" in extra else ["--stride", str(a.stride)]
        cmd = launcher + [pray, "render"] + src + ["--size", str(n), "--frames",
                                                    str(a.frames)] + stride + \
            ["--backend", a.backend, "--tf", a.tf, "--stats", stats, "--quiet"] + extra
        e = index.setdefault(tag, {"experiment": name, "dataset": ds, "size": n, "runs": []})
        e["runs"].append(os.path.basename(stats))
        if k == 0:
            e["command"] = " ".join(shlex.quote(c) for c in cmd).replace(ROOT + "/", "")
        if os.path.exists(stats) and not a.force:
            continue
        t0 = time.time()
        r = subprocess.run(cmd, capture_output=True, text=True, env=env)
        index[tag]["seconds"] = index[tag].get("seconds", 0) + time.time() - t0
        index[tag]["commit"] = git_commit()
        index[tag].setdefault("dates", []).append(time.strftime("%Y-%m-%d %H:%M"))
        if r.returncode != 0:
            msg = (r.stderr or r.stdout).strip().splitlines()
            index[tag]["error"] = msg[-1] if msg else "exit %d" % r.returncode
            log("%s failed: %s" % (tag, index[tag]["error"]))
        else:
            log("%s: %.0f s" % (tag, time.time() - t0))
    with open(os.path.join(out, "index.json"), "w") as f:
        json.dump(index, f, indent=1)
    return index


def median(values):
    v = sorted(x for x in values if isinstance(x, (int, float)) and not isinstance(x, bool))
    if not v:
        return None
    m = len(v) // 2
    return v[m] if len(v) % 2 else 0.5 * (v[m - 1] + v[m])


def combine(a, b_list):
    """The median over repeats of every number in a (a stats dict, list or number), element by
    element with the same place in each of b_list (a included)."""
    if isinstance(a, dict):
        return {k: combine(v, [b.get(k) if isinstance(b, dict) else None for b in b_list])
                for k, v in a.items()}
    if isinstance(a, list):
        return [combine(v, [b[i] if isinstance(b, list) and i < len(b) else None for b in b_list])
                for i, v in enumerate(a)]
    if isinstance(a, (int, float)) and not isinstance(a, bool):
        m = median(b_list)
        return a if m is None else (type(a)(m) if isinstance(a, int) and m == int(m) else m)
    return a


def load(out):
    index = json.load(open(os.path.join(out, "index.json")))
    for tag, e in index.items():
        runs = []
        for name in e.get("runs", [tag + ".json"]):
            path = os.path.join(out, "runs", name)
            if os.path.exists(path):
                runs.append(json.load(open(path)))
        e["stats"] = combine(runs[0], runs) if runs else None
        e["repeats"] = len(runs)
    return index


def frame_field(stats, key, skip_first=True):
    frames = stats["frames"][1:] if skip_first and len(stats["frames"]) > 1 else stats["frames"]
    return mean([f.get(key) for f in frames])


def phase(stats, key):
    frames = stats["frames"][1:] if len(stats["frames"]) > 1 else stats["frames"]
    return mean([(f.get("times_ms") or {}).get(key) for f in frames])


def tables(index, a, out, docs):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    commits = sorted({e.get("commit") or "unrecorded" for e in index.values()})
    runs_at = sorted({d for e in index.values() for d in e.get("dates", [])})
    family = cpu_family()
    L = ["# Reproduction of the dissertation's evaluation (Tables 5.2-5.15, Figures 5.6-5.21)",
         "", "Made by `tools/reproduce.py` from `out/reproduce/runs/*.json`; n/a = the "
         "statistic is missing or null in pray's stats.json (a run that failed or does not "
         "produce it).", "",
         "CPU: %s%s, %d cores; pray at %s; runs %s." % (
             cpu_name(), " (%s)" % family if family else "", os.cpu_count() or 0,
             ", ".join(commits), " to ".join([runs_at[0], runs_at[-1]]) if runs_at else "undated"),
         ""]
    ok = {t: e for t, e in index.items() if e.get("stats")}
    base = {t: e for t, e in ok.items() if e["experiment"] == "base"}
    datasets = list(dict.fromkeys(e["dataset"] for e in index.values()))
    sizes = sorted({e["size"] for e in index.values() if e["experiment"] == "base"})

    def pick(ds, exp, size=None):
        for e in ok.values():
            if e["dataset"] == ds and e["experiment"] == exp and (size is None or
                                                                 e["size"] == size):
                return e
        return None

    L += ["## Table 5.2 — dataset sizes", "", "| dataset | vertices | tets | external faces "
          "| bytes/tet |", "|---|---|---|---|---|"]
    for ds in datasets:
        e = pick(ds, "base")
        m = e["stats"].get("mesh", {}) if e else {}
        L.append("| %s | %s | %s | %s | %s |" % (ds, m.get("vertices", "n/a"),
                                                m.get("tets", "n/a"),
                                                m.get("external_faces", "n/a"),
                                                fmt(m.get("bytes_per_tet"), "%.1f")))
    L += ["", "## Table 5.3 — total application time (load + all frames) and per frame", "",
          "| dataset | " + " | ".join("%d^2 total s / ms per frame" % s for s in sizes) + " |",
          "|---|" + "---|" * len(sizes)]
    for ds in datasets:
        cells = []
        for s in sizes:
            e = pick(ds, "base", s)
            if not e:
                cells.append("n/a")
                continue
            st = e["stats"]
            tot = (st["config"].get("load_ms") or 0) + sum(
                (f.get("times_ms") or {}).get("total") or 0 for f in st["frames"])
            cells.append("%.1f / %s" % (tot / 1e3, fmt(st.get("summary", {})
                                                       .get("mean_total_ms"), "%.0f")))
        L.append("| %s | %s |" % (ds, " | ".join(cells)))

    big = (a.experiment_size or max(sizes)) if sizes else None
    L += ["", "## Figure 5.6 / Tables 5.5, 5.6-5.10, 5.12, 5.15 — phases at %s^2 (ms per frame, "
          "mean over frames 1..)" % big, "",
          "| dataset | " + " | ".join(PHASES) + " | decomp+distr % | render % | send % "
          "| merge % |", "|---|" + "---|" * (len(PHASES) + 4)]
    chart_rows = []
    for ds in datasets:
        e = pick(ds, "base", big)
        if not e:
            continue
        st = e["stats"]
        ph = {k: phase(st, k) for k in PHASES}
        tot = ph["total"]

        def pct(*keys):
            vals = [ph[k] for k in keys]
            if tot is None or any(v is None for v in vals):
                return "n/a"
            return "%.1f" % (100 * sum(vals) / tot)
        L.append("| %s | %s | %s | %s | %s | %s |" % (
            ds, " | ".join(fmt(ph[k], "%.1f") for k in PHASES), pct("decomposition",
                                                                    "distribution"),
            pct("render"), pct("send"), pct("merge")))
        chart_rows.append((ds, ph, e["command"]))
    charts = []
    if chart_rows:
        fig, ax = plt.subplots(figsize=(7, 4))
        bottom = [0.0] * len(chart_rows)
        for k in PHASES[:-1]:
            vals = [r[1][k] or 0 for r in chart_rows]
            ax.bar([r[0] for r in chart_rows], vals, bottom=bottom, label=k)
            bottom = [b + v for b, v in zip(bottom, vals)]
        ax.set_ylabel("ms per frame")
        ax.set_title("Timing breakdown (Fig. 5.6 analogue), %s^2" % big)
        ax.legend(fontsize=7)
        fig.tight_layout()
        p = os.path.join(docs, "reproduce_breakdown.png")
        fig.savefig(p, dpi=100)
        plt.close(fig)
        charts.append((p, "; ".join(r[2] for r in chart_rows)))

    L += ["", "## Figure 5.7 — variation of p (mean ms per frame)", "",
          "| dataset | " + " | ".join(a.p_values.split(",")) + " |",
          "|---|" + "---|" * len(a.p_values.split(","))]
    for ds in datasets:
        L.append("| %s | %s |" % (ds, " | ".join(
            fmt((pick(ds, "p" + p) or {}).get("stats", {}) and
                pick(ds, "p" + p)["stats"].get("summary", {}).get("mean_total_ms"), "%.0f")
            for p in a.p_values.split(","))))

    L += ["", "## Figures 5.8-5.10 — load-estimation accuracy (estimate_error, mean over "
          "frames)", "", "The estimate each run planned with: the last frame's per-pixel costs "
          "where they were (the dissertation's; pray's on 2 devices, the base runs) and those "
          "costs warped to the new camera (pray's from 4 devices on: --virtual-devices 64).", "",
          "| dataset | estimate | stride 2 | stride 10 | stride 40 |", "|---|---|---|---|---|"]
    fig, ax = plt.subplots(figsize=(7, 4))
    drew = False
    for ds, label, runs in [(ds, label, runs) for ds in datasets for label, runs in
                            (("last frame's", ("base", "stride10", "stride40")),
                             ("warped", ("virtual64", "stride10_v64", "stride40_v64")))]:
        cells = []
        for exp in runs:
            e = pick(ds, exp, big)
            v = frame_field(e["stats"], "estimate_error") if e else None
            cells.append(fmt(v))
            if e:
                ys = [f.get("estimate_error") for f in e["stats"]["frames"]]
                if any(isinstance(y, (int, float)) for y in ys):
                    ax.plot([y if isinstance(y, (int, float)) else float("nan") for y in ys],
                            label="%s %s" % (ds, exp))
                    drew = True
        L.append("| %s | %s | %s |" % (ds, label, " | ".join(cells)))
    if drew:
        ax.set_xlabel("frame")
        ax.set_ylabel("estimate_error")
        ax.legend(fontsize=7)
        p = os.path.join(docs, "reproduce_estimate_error.png")
        fig.savefig(p, dpi=100)
        charts.append((p, "runs base/stride10/stride40 and virtual64/stride10_v64/stride40_v64 "
                          "of the commands in out/reproduce/index.json"))
    plt.close(fig)

    L += ["", "## Table 5.4 — tile cost std-dev vs regular 32x32; Tables 5.12-5.14", "",
          "Load imbalance on 64 devices (--virtual-devices 64: the frame's tiles scheduled on 64 "
          "devices and judged with their measured costs), PRay (adaptive + Makespan) against the "
          "traditional scheme (regular 32x32 + random, every visible face projected per device: "
          "--projection all) and against random assignment of PRay's own adaptive tiles; gain = "
          "traditional / PRay.", "",
          "| dataset | tile_cost_stddev_vs_regular32 | message/raw bytes | load imbalance "
          "(adaptive+makespan, 64) | (adaptive+random, 64) | (regular:32 + random, 64) | gain "
          "| lost rays |",
          "|---|---|---|---|---|---|---|---|"]
    for ds in datasets:
        e, pv, pl = pick(ds, "base", big), pick(ds, "virtual64"), pick(ds, "plain64")
        pr = pick(ds, "random64")
        st = e["stats"] if e else None
        li = frame_field(pv["stats"], "virtual_load_imbalance") if pv else None
        lp = frame_field(pl["stats"], "virtual_load_imbalance") if pl else None
        lr = frame_field(pr["stats"], "virtual_load_imbalance") if pr else None
        ratio = None
        ranked = [pick(ds, "ranks" + R) for R in (a.ranks.split(",") if a.ranks else [])]
        ranked = [r["stats"] for r in ranked if r and r.get("stats")]
        msg = ranked[-1] if ranked else st  # message sizes need ranks: the most ranks run
        if msg:
            mb = [f.get("message_bytes") for f in msg["frames"]]
            rb = [f.get("raw_bytes") for f in msg["frames"]]
            if all(isinstance(x, (int, float)) for x in mb + rb) and sum(rb):
                ratio = sum(mb) / sum(rb)
        L.append("| %s | %s | %s | %s | %s | %s | %s | %s |" % (
            ds, fmt(frame_field(st, "tile_cost_stddev_vs_regular32") if st else None),
            fmt(ratio), fmt(li), fmt(lr), fmt(lp), fmt(lp / li if li and lp else None, "%.2f"),
            st.get("summary", {}).get("lost_rays", "n/a") if st else "n/a"))

    L += ["", "## Table 5.12 — each rank's frame, by phase (real ranks)", "",
          "From frames[].ranks of the runs under mpirun (ms per frame, mean over frames 1..): "
          "a leader's wait for its plan, render, encoding and sending (of its previous result); "
          "the master's wait for sub-images after its own tiles, render and plan delivery.  "
          "merged = sub-images the master merged while its own tiles rendered, a frame.", "",
          "| dataset | ranks | rank | wait | render | encode | send | merged |",
          "|---|---|---|---|---|---|---|---|"]
    for ds in datasets:
        for R in (a.ranks.split(",") if a.ranks else []):
            e = pick(ds, "ranks" + R)
            frames = (e["stats"]["frames"][1:] if e else [])
            frames = [f for f in frames if f.get("ranks")]
            if not frames:
                continue
            merged = mean([f.get("merged_while_rendering") for f in frames])
            for r in range(len(frames[0]["ranks"])):
                cells = [fmt(mean([f["ranks"][r].get(k) for f in frames if r < len(f["ranks"])]),
                             "%.1f") for k in ("wait_ms", "render_ms", "encode_ms", "send_ms")]
                L.append("| %s | %s | %d | %s | %s |" % (ds, R, r, " | ".join(cells),
                                                        fmt(merged, "%.2f") if r == 0 else ""))

    L += ["", "## Figures 5.12-5.21 — simulated devices (--virtual-devices P) and real ranks",
          "", "| dataset | run | virtual_load_imbalance | load_imbalance | ms per frame |",
          "|---|---|---|---|---|"]
    fig, ax = plt.subplots(figsize=(7, 4))
    drew = False
    for ds in datasets:
        xs, ys = [], []
        for P in a.virtual.split(","):
            e = pick(ds, "virtual" + P)
            v = frame_field(e["stats"], "virtual_load_imbalance") if e else None
            L.append("| %s | P = %s | %s | %s | %s |" % (
                ds, P, fmt(v), fmt(frame_field(e["stats"], "load_imbalance") if e else None),
                fmt(e["stats"].get("summary", {}).get("mean_total_ms") if e else None, "%.0f")))
            if v is not None:
                xs.append(int(P))
                ys.append(v)
        for R in (a.ranks.split(",") if a.ranks else []):
            e = pick(ds, "ranks" + R)
            L.append("| %s | %s ranks | n/a | %s | %s |" % (
                ds, R, fmt(frame_field(e["stats"], "load_imbalance") if e else None),
                fmt(e["stats"].get("summary", {}).get("mean_total_ms") if e else None, "%.0f")))
        if xs:
            ax.plot(xs, ys, "o-", label=ds)
            drew = True
    if drew:
        ax.set_xscale("log", base=2)
        ax.set_xlabel("simulated devices P")
        ax.set_ylabel("load imbalance (eq. 4.10)")
        ax.legend(fontsize=7)
        p = os.path.join(docs, "reproduce_virtual_imbalance.png")
        fig.savefig(p, dpi=100)
        charts.append((p, "runs virtual* of out/reproduce/index.json"))
    plt.close(fig)
    L += ["", "## Table 5.11 — cache miss rate", "", "n/a: needs hardware counters (perf), not "
          "collected by pray.", "", "## Runs that failed", ""]
    for t, e in index.items():
        if e.get("error") or not e.get("stats"):
            L.append("- `%s`: %s" % (t, e.get("error", "no stats")))
    L += ["", "## Commands", "", "```"] + ["%s" % e["command"] for e in index.values()] + ["```"]
    for path in [os.path.join(out, "tables.md"), os.path.join(docs, "reproduce_tables.md")]:
        with open(path, "w") as f:
            f.write("\n".join(L) + "\n")
    md = ["# Reproduction charts", "", "Tables: [reproduce_tables.md](reproduce_tables.md) (made with the "
          "charts by `/usr/bin/python3 tools/reproduce.py %s`)." % " ".join(sys.argv[1:]),
          ""]
    for p, cmd in charts:
        md += ["![%s](%s)" % (os.path.basename(p), os.path.basename(p)), "",
               "Made by: `%s`" % cmd.replace(ROOT + "/", ""), ""]
    with open(os.path.join(docs, "reproduce.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    log("wrote %s and %d charts" % (os.path.join(out, "tables.md"), len(charts)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n", 1)[1])
    ap.add_argument("--datasets", default="delta-medium,post-medium,torso-medium,"
                    "bracket-medium,wavelet-medium")
    ap.add_argument("--sizes", default="1024,2048,4096")
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--stride", type=float, default=2)
    ap.add_argument("--backend", default="auto")
    ap.add_argument("--tf", default="rainbow")
    ap.add_argument("--p-values", default="1.5,2.0,2.5,2.9,3.5,4.0")
    ap.add_argument("--virtual", default="2,4,8,16,32,64")
    ap.add_argument("--ranks", default="1,2", help="real MPI ranks ('' to skip)")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "reproduce"))
    ap.add_argument("--docs", default=os.path.join(ROOT, "docs", "benchmarks"))
    ap.add_argument("--force", action="store_true", help="re-run runs whose stats exist")
    ap.add_argument("--experiment-size", type=int, default=0,
                    help="image size of the p, stride, plain, virtual and ranks runs (0: largest)")
    ap.add_argument("--repeats", type=int, default=1,
                    help="runs of each experiment, interleaved; the tables take their median")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--medium", action="store_true")
    ap.add_argument("--tables-only", action="store_true")
    a = ap.parse_args()
    if a.medium:
        a.datasets = "delta-small,post-small,torso-small,bracket-small,wavelet-small"
        a.sizes, a.experiment_size, a.frames = "1024,2048,4096", 2048, 6
        a.p_values, a.virtual = "2.0,2.9,3.5", "8,16,64,256"
        a.repeats = max(a.repeats, 3)
    if a.quick:
        a.datasets, a.sizes, a.frames = "cube-26,bracket-small", "512,1024", 6
        a.p_values, a.virtual, a.ranks = "2.0,2.9", "4,16", "2"
    os.makedirs(a.docs, exist_ok=True)
    if not a.tables_only:
        missing = [d for d in a.datasets.split(",") if not d.startswith("scene:") and
                   not os.path.exists(os.path.join(ROOT, "out", "datasets", d + ".vtk"))]
        if missing:
            print("reproduce: missing datasets %s: run datasets/generate.py first (see "
                  "datasets/README.md)" % ", ".join(missing), file=sys.stderr)
            return 2
        run_all(a, a.out)
    tables(load(a.out), a, a.out, a.docs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
