#!/usr/bin/env python3
"""pray side by side with VTK's and ParaView's unstructured-grid volume renderers.

    tools/peers/run.sh                 # installs what it needs, then runs this with defaults
    /usr/bin/python3 tools/peers/run_peers.py [--datasets cube-64,bracket-small,wavelet-small]
        [--sizes 512,1024] [--repeats 3] [--rotate 20,30,0] [--tf rainbow] [--density 1]
        [--threads 2] [--renderers LIST] [--quick]

For every dataset and image size: the same mesh file, transfer function (written once to
out/peers/tf.txt and given to everyone), view (tools/peers/view.py: pray's camera restated as
a VTK camera) and image size, rendered by
  pray-reference  `pray render --backend reference` (ground truth, double, converged)
  pray-default    `pray render` with no --backend: the path pray's race chose on this
                  machine (the primary row: the targets are pray's default against the peers)
  pray-opencl, pray-cpu
  vtk-bunyk       vtkUnstructuredGridVolumeRayCastMapper (Bunyk), its default integrator
  vtk-zsweep      vtkUnstructuredGridVolumeZSweepMapper (one thread by design; only at the
                  smallest size of the first small dataset, one frame: it is very slow)
  vtk-pt          vtkProjectedTetrahedraMapper (OpenGL on Mesa llvmpipe under Xvfb)
  pv-pt, pv-bunyk ParaView pvbatch --symmetric under `mpirun -np 2` (sort-last, IceT), the
                  representation's "Projected tetra" / "Bunyk ray cast" mappers
  pv-bunyk-1      ParaView's Bunyk mapper on 1 rank x 2 threads (under 2 ranks its composite
                  leaves out most of the volume; see "coverage")
Equal threads: pray uses the machine's 2 cores (PoCL's 2 compute units / 2 host threads), VTK's
Bunyk mapper SetNumberOfThreads(2), llvmpipe LP_NUM_THREADS=2, ParaView 2 ranks x 1 thread
(pv-bunyk-1: 1 rank x 2 threads).
Time per frame: median wall time of the render call over --repeats frames after a warm-up frame
(pray: times_ms.total of frames 1.. of a `--frames 1+N --stride 0` run, no image written; VTK:
vtkRenderWindow::Render(); ParaView: Render(view) on rank 0).  Loading is reported separately.
Error: RMSE over all pixels of RGB composited over black (8-bit peers and pray's EXR alike,
values in [0, 1]) against pray-reference.  Dark seams: pixels inside the reference's footprint
(alpha > 0.05) whose luminance is below 0.6 x the median of their 5 x 5 neighbourhood while the
reference at that pixel is not (>= 0.85 x its own median) — lines the renderer drew and the
true image does not have; a crop of the worst 64 x 64 window is saved.  Coverage: the fraction
of the reference's footprint (alpha > 0.05) where the renderer's luminance is at least half the
reference's; below 0.95 the image leaves out part of the volume, and such a run is not counted
as "the best ParaView mapper" (docs/benchmarks/peers.md says which).
Writes out/peers/results.json, out/peers/*.png, docs/benchmarks/peers.md,
docs/benchmarks/peers_time_vs_error.png and docs/benchmarks/peers_images.png.
"""
import argparse
import datetime
import json
import os
import platform
import shlex
import shutil
import signal
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
from exr import read_exr  # noqa: E402
from view import load_tf, write_tf  # noqa: E402

PY = "/usr/bin/python3"
ALL = ["pray-default", "pray-opencl", "pray-cpu", "vtk-bunyk", "vtk-zsweep", "vtk-pt", "pv-pt", "pv-bunyk",
       "pv-bunyk-1"]
LABEL = {"pray-reference": "pray reference", "pray-default": "pray (default path)",
         "pray-opencl": "pray opencl (PoCL)",
         "pray-cpu": "pray cpu", "vtk-bunyk": "VTK Bunyk ray cast",
         "vtk-zsweep": "VTK ZSweep", "vtk-pt": "VTK projected tetra (llvmpipe)",
         "pv-pt": "ParaView projected tetra, 2 ranks", "pv-bunyk": "ParaView Bunyk, 2 ranks",
         "pv-bunyk-1": "ParaView Bunyk, 1 rank x 2 threads"}


def log(msg):
    print("peers: " + msg, flush=True)


def run(cmd, timeout, env=None, quiet=True):
    """(returncode, stdout, stderr, seconds); returncode 124 on timeout."""
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=env, start_new_session=True)
    try:
        out, err = p.communicate(timeout=timeout)
        rc = p.returncode
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)  # the process group we started, nothing else
        out, err = p.communicate()
        rc = 124
    return rc, out, err, time.perf_counter() - t0


def last_error(text):
    lines = [ln.strip() for ln in (text or "").splitlines() if ln.strip()]
    keep = [ln for ln in lines if "ERR" in ln or "Error" in ln or "error" in ln]
    return (keep or lines or ["(no output)"])[-1][:300]


# ------------------------------------------------------------------------------------------
# images and metrics

def to_rgb(img):
    """float RGB in [0, 1], composited over black, row 0 at the top."""
    if img.dtype == np.uint8:
        img = img.astype(np.float32) / 255.0
    return np.clip(img[..., :3], 0.0, 1.0)


def load_image(path):
    if path.endswith(".exr"):
        return read_exr(path)
    if path.endswith(".npy"):
        return np.load(path)
    import matplotlib.image as mpimg
    return mpimg.imread(path)


def median5(y):
    from numpy.lib.stride_tricks import sliding_window_view
    pad = np.pad(y, 2, mode="edge")
    return np.median(sliding_window_view(pad, (5, 5)), axis=(-1, -2))


def seams(rgb, ref_rgb, ref_alpha):
    y = rgb.max(axis=2)
    yr = ref_rgb.max(axis=2)
    m, mr = median5(y), median5(yr)
    foot = ref_alpha > 0.05
    mask = foot & (m > 0.02) & (y < 0.6 * m) & (yr >= 0.85 * mr)
    return mask


def coverage(rgb, ref_rgb, ref_alpha):
    """Fraction of the reference's footprint where the image has at least half the
    reference's luminance: 1 for a complete picture, low where parts of the volume are
    missing."""
    foot = ref_alpha > 0.05
    if not foot.any():
        return 1.0
    y, yr = rgb.max(axis=2), ref_rgb.max(axis=2)
    return float((y[foot] >= 0.5 * yr[foot]).mean())


def worst_window(mask, size=64):
    if not mask.any():
        return None
    from numpy.lib.stride_tricks import sliding_window_view
    s = np.cumsum(np.cumsum(np.pad(mask.astype(np.int64), ((1, 0), (1, 0))), 0), 1)
    h, w = mask.shape
    size = min(size, h, w)
    box = s[size:, size:] - s[:-size, size:] - s[size:, :-size] + s[:-size, :-size]
    r, c = np.unravel_index(np.argmax(box), box.shape)
    del sliding_window_view
    return int(r), int(c), size


def save_png(path, rgb):
    import matplotlib.image as mpimg
    mpimg.imsave(path, np.clip(rgb, 0, 1))


# ------------------------------------------------------------------------------------------

class Runner:
    def __init__(self, a):
        self.a = a
        self.out = os.path.abspath(a.out)
        os.makedirs(self.out, exist_ok=True)
        self.pray_bin = os.path.join(ROOT, "build", "pray")
        self.tf = os.path.join(self.out, "tf.txt")
        write_tf(load_tf(a.tf), self.tf)
        self.env = dict(os.environ)
        self.env.update({"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
                         "OMPI_MCA_btl_vader_single_copy_mechanism": "none",
                         "OMPI_MCA_rmaps_base_oversubscribe": "1",
                         "POCL_CACHE_DIR": os.path.join(ROOT, "build", "pocl-cache")})
        self.xvfb = None
        self.results = []
        self.commands = {}
        self.extra_meta = {}
        prev = os.path.join(self.out, "results.json")
        if a.append and os.path.exists(prev):  # add to an earlier run (e.g. a second view)
            old = json.load(open(prev))
            self.results = old["results"]
            self.extra_meta = dict(old["meta"])
            self.extra_meta.setdefault("appended_runs", [])

    def start_x(self):
        if self.a.display:  # use the given X server instead of starting Xvfb
            self.env["DISPLAY"] = self.a.display
            return
        disp = ":%d" % (90 + os.getpid() % 9)
        self.xvfb = subprocess.Popen(["Xvfb", disp, "-screen", "0", "4200x4200x24", "-nolisten",
                                      "tcp"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(1.5)
        self.env["DISPLAY"] = disp

    def stop_x(self):
        if self.xvfb:
            self.xvfb.terminate()
            self.xvfb.wait(timeout=10)

    # -- pray ----------------------------------------------------------------------------
    def pray_common(self, mesh, size):
        a = self.a
        # extinction per world unit, as view.py's vtk_opacity hands it to VTK and ParaView
        return [self.pray_bin, "render", "--mesh", mesh, "--size", str(size), "--rotate", a.rotate,
                "--tf", self.tf, "--density", str(a.density), "--opacity-unit-distance", "1",
                "--quiet"]

    def pray(self, backend, mesh, tag, size, timed=True):
        a = self.a
        # default: what a user gets (the raced path, its own thread count)
        dev = [] if backend in ("opencl", "default") else ["--devices", str(a.threads)]
        chosen = [] if backend == "default" else ["--backend", backend]
        img = os.path.join(self.out, "%s_%d_pray-%s.exr" % (tag, size, backend))
        st1 = os.path.join(self.out, "%s_%d_pray-%s_image.json" % (tag, size, backend))
        cmd = self.pray_common(mesh, size) + chosen + dev + ["--out", img, "--stats", st1]
        self.commands.setdefault("pray-" + backend, " ".join(shlex.quote(c) for c in cmd))
        rc, out, err, secs = run(cmd, a.timeout, self.env)
        res = {"renderer": "pray-" + backend, "image": img}
        if rc != 0:
            res["error"] = "exit %d: %s" % (rc, last_error(err or out))
            return res
        s1 = json.load(open(st1))
        f0 = s1["frames"][0]
        res.update({"lost_rays": f0.get("lost_rays"), "rays": f0.get("rays"),
                    "steps": f0.get("steps"), "load_s": s1["config"].get("load_ms", 0) / 1e3,
                    "threads": a.threads, "devices": s1["config"].get("backend_devices"),
                    "path": s1["config"].get("path", {}).get("chosen")})
        if not timed:
            res["frame_s"] = [f0["times_ms"]["total"] / 1e3 - f0.get("write_ms", 0) / 1e3]
            res["note"] = "one frame (image run), not repeated"
            return res
        st = os.path.join(self.out, "%s_%d_pray-%s_timing.json" % (tag, size, backend))
        cmd = self.pray_common(mesh, size) + chosen + dev + \
            ["--frames", str(1 + a.repeats), "--stride", "0", "--stats", st]
        rc, out, err, secs = run(cmd, a.timeout, self.env)
        if rc != 0:
            res["error"] = "timing run exit %d: %s" % (rc, last_error(err or out))
            return res
        s = json.load(open(st))
        frames = s["frames"][1:]
        res["frame_s"] = [f["times_ms"]["total"] / 1e3 for f in frames]
        res["render_ms"] = [f["times_ms"].get("render") for f in frames]
        res["steps_per_s"] = float(np.median([f["steps"] / (f["times_ms"]["render"] / 1e3)
                                              for f in frames if f["times_ms"].get("render")]))
        res["lost_rays"] = max(f.get("lost_rays") or 0 for f in s["frames"])
        res["warmup_s"] = s["frames"][0]["times_ms"]["total"] / 1e3
        return res

    # -- VTK -------------------------------------------------------------------------------
    def vtk(self, mapper, mesh, tag, size, repeats=None):
        a = self.a
        img = os.path.join(self.out, "%s_%d_vtk-%s.npy" % (tag, size, mapper))
        cmd = [PY, os.path.join(HERE, "vtk_render.py"), "--mesh", mesh, "--mapper", mapper,
               "--width", str(size), "--height", str(size), "--rotate", a.rotate,
               "--tf", self.tf, "--density", str(a.density), "--threads", str(a.threads),
               "--repeats", str(a.repeats if repeats is None else repeats), "--out", img]
        self.commands.setdefault("vtk-" + mapper, " ".join(shlex.quote(c) for c in cmd))
        env = dict(self.env, LP_NUM_THREADS=str(a.threads))
        timeout = a.zsweep_timeout if mapper == "zsweep" else a.timeout
        rc, out, err, secs = run(cmd, timeout, env)
        res = {"renderer": "vtk-" + mapper, "image": img}
        if rc == 124:
            res["error"] = "timed out after %d s (no frame finished)" % timeout
            return res
        line = [ln for ln in out.splitlines() if ln.startswith("{")]
        if rc != 0 or not line:
            res["error"] = "exit %d: %s" % (rc, last_error(err or out))
            return res
        r = json.loads(line[-1])
        res.update({k: r[k] for k in ("load_s", "warmup_s", "frame_s", "threads", "vtk",
                                      "class", "unit_distance") if k in r})
        if not res["frame_s"]:
            res["frame_s"] = [res["warmup_s"]]
            res["note"] = "single frame incl. set-up (too slow to repeat)"
        warn = [ln for ln in err.splitlines() if "WARN" in ln or "ERR" in ln]
        if warn:
            res["warnings"] = len(warn)
            res["warning_sample"] = warn[0][-160:]
        return res

    # -- ParaView --------------------------------------------------------------------------
    def paraview(self, mapper, mesh, tag, size, ranks=None):
        """ParaView's `mapper` on `ranks` ranks (default: --threads ranks of 1 thread each;
        else --threads / ranks threads per rank)."""
        a = self.a
        key = {"Projected tetra": "pv-pt", "Bunyk ray cast": "pv-bunyk", "Z sweep": "pv-zsweep"}
        name = key[mapper] + ("" if ranks is None else "-%d" % ranks)
        ranks = a.threads if ranks is None else ranks
        per_rank = max(1, a.threads // ranks)
        img = os.path.join(self.out, "%s_%d_%s.png" % (tag, size, name))
        js = os.path.join(self.out, "%s_%d_%s.json" % (tag, size, name))
        for p in (img, js):
            if os.path.exists(p):
                os.remove(p)
        cmd = ["mpirun", "-np", str(ranks), "--oversubscribe", "-x", "DISPLAY", "-x",
               "LP_NUM_THREADS", "pvbatch", "--symmetric", os.path.join(HERE, "pv_render.py"),
               "--mesh", mesh, "--mapper", mapper, "--width", str(size), "--height", str(size),
               "--rotate", a.rotate, "--tf", self.tf, "--density", str(a.density),
               "--threads", str(per_rank), "--repeats", str(a.repeats), "--out", img, "--json",
               js]
        self.commands.setdefault(name, " ".join(shlex.quote(c) for c in cmd))
        env = dict(self.env, LP_NUM_THREADS=str(per_rank))
        for attempt in range(4):
            rc, out, err, secs = run(cmd, a.timeout, env)
            # Two ranks opening Xvfb at once sometimes get no connection (XOpenDisplay fails,
            # intermittently, here): try again, and say so in the results.
            if "bad X server connection" not in (err or "") + (out or ""):
                break
            time.sleep(1)
        res = {"renderer": name, "image": img}
        if attempt:
            res["x_retries"] = attempt
        if rc != 0 or not os.path.exists(js):
            res["error"] = ("timed out after %d s" % a.timeout if rc == 124 else
                            "exit %d: %s" % (rc, last_error(err or out)))
            return res
        r = json.load(open(js))
        res.update({k: r[k] for k in ("load_s", "warmup_s", "frame_s", "ranks",
                                      "threads_per_rank") if k in r})
        res["threads"] = r.get("ranks", ranks) * r.get("threads_per_rank", 1)
        return res

    # -- one dataset -----------------------------------------------------------------------
    def dataset(self, tag, mesh, sizes, renderers, first_small):
        info = json.loads(subprocess.run([self.pray_bin, "info", mesh], capture_output=True,
                                         text=True).stdout)
        for size in sizes:
            log("%s at %d^2" % (tag, size))
            ref = self.pray("reference", mesh, tag, size, timed=False)
            if "error" in ref:
                log("  reference failed: " + ref["error"])
                continue
            ref_img = load_image(ref["image"])
            ref_rgb, ref_alpha = to_rgb(ref_img), ref_img[..., 3]
            rows = [ref]
            for r in renderers:
                t0 = time.time()
                if r.startswith("pray-"):
                    res = self.pray(r[5:], mesh, tag, size)
                elif r == "vtk-zsweep":
                    if not (first_small and size == min(sizes)):
                        continue
                    res = self.vtk("zsweep", mesh, tag, size, repeats=0)
                elif r.startswith("vtk-"):
                    res = self.vtk(r[4:], mesh, tag, size)
                elif r == "pv-pt":
                    res = self.paraview("Projected tetra", mesh, tag, size)
                elif r == "pv-bunyk":
                    res = self.paraview("Bunyk ray cast", mesh, tag, size)
                elif r == "pv-bunyk-1":
                    res = self.paraview("Bunyk ray cast", mesh, tag, size, ranks=1)
                else:
                    continue
                log("  %-12s %s (%.0f s)" % (r, res.get("error") or
                                             "%.3f s/frame" % np.median(res["frame_s"]),
                                             time.time() - t0))
                rows.append(res)
            for res in rows:
                res.update({"dataset": tag, "size": size, "tets": info["tets"]})
                if "frame_s" in res:
                    res["time_s"] = float(np.median(res["frame_s"]))
                if "error" in res or not os.path.exists(res["image"]):
                    continue
                img = load_image(res["image"])
                if img.shape[:2] != ref_rgb.shape[:2]:
                    res["error"] = "image is %dx%d" % (img.shape[1], img.shape[0])
                    continue
                rgb = to_rgb(img)
                res["rmse"] = float(np.sqrt(((rgb - ref_rgb) ** 2).mean()))
                res["max_abs"] = float(np.abs(rgb - ref_rgb).max())
                res["coverage"] = coverage(rgb, ref_rgb, ref_alpha)
                mask = seams(rgb, ref_rgb, ref_alpha)
                res["seam_pixels"] = int(mask.sum())
                png = os.path.join(self.out, "%s_%d_%s.png" % (tag, size, res["renderer"]))
                if os.path.abspath(png) != os.path.abspath(res["image"]):
                    save_png(png, rgb)
                res["png"] = png
                win = worst_window(mask)
                if win:
                    r0, c0, n = win
                    crop = np.concatenate([rgb[r0:r0 + n, c0:c0 + n],
                                           ref_rgb[r0:r0 + n, c0:c0 + n]], axis=1)
                    crop = np.repeat(np.repeat(crop, 4, 0), 4, 1)
                    cp = os.path.join(self.out, "%s_%d_%s_seams.png" % (tag, size,
                                                                         res["renderer"]))
                    save_png(cp, crop)
                    res["seam_crop"] = cp
                    res["seam_window"] = [r0, c0, n]
                if res["renderer"] != "pray-reference" and ref.get("steps") and "time_s" in res:
                    res["equiv_steps_per_s"] = ref["steps"] / res["time_s"]
            q = np.round(ref_rgb * 255) / 255
            floor = float(np.sqrt(((q - ref_rgb) ** 2).mean()))
            for res in rows:
                res["rmse_8bit_floor"] = floor
            self.results += rows
            self.save()

    def save(self):
        meta = machine_info()
        this = {"args": vars(self.a), "commands": self.commands,
                "date": datetime.datetime.now().isoformat(timespec="seconds")}
        if self.extra_meta:  # --append: the first run's meta stays, this one is listed
            meta.update(self.extra_meta)
            meta["appended_runs"] = [r for r in meta["appended_runs"]
                                     if r.get("args", {}).get("label") != self.a.label] + [this]
        else:
            meta.update(this)
        with open(os.path.join(self.out, "results.json"), "w") as f:
            json.dump({"meta": meta, "results": self.results}, f, indent=1)


def machine_info():
    cpu = platform.processor()
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    def version(cmd):
        try:
            return subprocess.run(cmd, capture_output=True, text=True, timeout=60).stdout.strip()
        except Exception:
            return "?"
    return {"cpu": cpu, "cores": os.cpu_count(),
            "pray": version([os.path.join(ROOT, "build", "pray"), "--version"]),
            "paraview": version(["pvbatch", "--version"]).splitlines()[-1:] or "?",
            "mesa": version(["sh", "-c", "DISPLAY= glxinfo -B 2>/dev/null | grep -i 'OpenGL renderer' || true"])}


def ensure_datasets(names):
    out = os.path.join(ROOT, "out", "datasets")
    paths = {}
    for n in names:
        p = os.path.join(out, n + ".vtk")
        if not os.path.exists(p):
            fam, _, rest = n.partition("-")
            cmd = [PY, os.path.join(ROOT, "datasets", "generate.py"), fam]
            if fam == "cube":
                cmd += ["--cube", rest]
            elif rest in ("small", "medium", "large"):
                cmd += ["--size", rest]
            log("generating " + n)
            subprocess.run(cmd, check=True)
        paths[n] = p
    return paths


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n", 1)[1])
    ap.add_argument("--datasets", default="cube-64,bracket-small,wavelet-small")
    ap.add_argument("--sizes", default="512,1024")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--rotate", default="20,30,0")
    ap.add_argument("--tf", default="rainbow")
    ap.add_argument("--density", type=float, default=1.0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--renderers", default=",".join(ALL))
    ap.add_argument("--timeout", type=int, default=400, help="seconds per render process")
    ap.add_argument("--zsweep-timeout", type=int, default=300)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "peers"))
    ap.add_argument("--docs", default=os.path.join(ROOT, "docs", "benchmarks"))
    ap.add_argument("--append", action="store_true",
                    help="add to out/peers/results.json instead of replacing it")
    ap.add_argument("--label", help="suffix for the dataset names of this run (e.g. axis)")
    ap.add_argument("--display", help="use this X display instead of starting our own Xvfb")
    ap.add_argument("--quick", action="store_true",
                    help="small check: bracket-small at 256^2, 1 repeat")
    ap.add_argument("--report-only", action="store_true",
                    help="rewrite the report from out/peers/results.json")
    a = ap.parse_args()
    if a.quick:
        a.datasets, a.sizes, a.repeats = "bracket-small", "256", 1
    if a.report_only:
        import report
        report.write(os.path.join(a.out, "results.json"), a.docs)
        return 0
    if not os.path.exists(os.path.join(ROOT, "build", "pray")):
        print("peers: build/pray is missing (cmake -S . -B build && make -C build pray)",
              file=sys.stderr)
        return 2
    names = [n for n in a.datasets.split(",") if n]
    sizes = [int(s) for s in a.sizes.split(",")]
    renderers = [r for r in a.renderers.split(",") if r]
    paths = ensure_datasets(names)
    runner = Runner(a)
    runner.start_x()
    t0 = time.time()
    try:
        first_small = next((n for n in names if not n.startswith("cube")), names[0])
        for n in names:
            tag = n + ("@" + a.label if a.label else "")
            runner.dataset(tag, paths[n], sizes, renderers, n == first_small)
    finally:
        runner.stop_x()
    runner.save()
    log("measured in %.0f s" % (time.time() - t0))
    import report
    report.write(os.path.join(runner.out, "results.json"), a.docs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
