#!/usr/bin/env python3
"""The measurements of docs/benchmarks/cluster/NOTES.md, runs of two builds interleaved.

    measure.py WHAT --base BASE_PRAY --new NEW_PRAY [--out DIR] [--repeats N]

WHAT:
  plan       64 virtual devices, 1024^2 and 4096^2, the CAD part and the wavelet, 8 frames at
             2 degrees a frame, serial and --pipeline (new build): per frame the decomposition,
             times_ms.plan_critical, the modelled 64-device frame (the 2 devices' render time
             summed, over 64), imbalance and estimate error.
  write      4096^2, 3 frames, PNG and EXR, base and new interleaved: write_ms and file sizes.
  animation  4096^2, 12 frames, no output and PNG output (new build): wall time against the
             frames' time plus one frame's write.
  demo       tools/demo.sh's frames (512^2, 12 frames), with and without PNG output, base and
             new interleaved.
One JSON line a run or frame on stdout.  Meshes: datasets/generate.py --tets 330000 bracket and
--tets 300000 wavelet, under out/datasets/.  The machine may be shared: compare only runs of
one invocation.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
MESH = {"bracket": "out/datasets/bracket-t330000.vtk", "wavelet": "out/datasets/wavelet-t300000.vtk"}
DEMO = ["--scene", "demo", "--size", "512", "--stride", "6", "--rotate", "70,0,0", "--tf", "rainbow",
        "--density", "0.6"]


def run(pray, args, workdir, out=None):
    d = tempfile.mkdtemp(dir=workdir)
    stats = os.path.join(d, "s.json")
    cmd = [pray, "render", "--quiet", "--stats", stats] + args
    if out:
        cmd += ["--out", os.path.join(d, out)]
    t0 = time.time()
    subprocess.run(cmd, check=True, cwd=ROOT)
    wall = time.time() - t0
    with open(stats) as f:
        s = json.load(f)
    sizes = [os.path.getsize(os.path.join(d, n)) for n in sorted(os.listdir(d)) if n != "s.json"]
    subprocess.run(["rm", "-rf", d], check=True)
    return s, wall, sizes


def emit(record):
    print(json.dumps(record), flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=["plan", "write", "animation", "demo"])
    ap.add_argument("--base", default=os.path.join(ROOT, "out/base/build/pray"))
    ap.add_argument("--new", default=os.path.join(ROOT, "build/pray"))
    ap.add_argument("--out", default=os.path.join(ROOT, "out"))
    ap.add_argument("--repeats", type=int, default=2)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    builds = {"base": a.base, "new": a.new}
    if a.what == "plan":
        for size in [1024, 4096]:
            for mesh in MESH:
                for pipeline in [False, True]:
                    s, _, _ = run(a.new, ["--mesh", MESH[mesh], "--size", str(size), "--frames", "8",
                                          "--stride", "2", "--virtual-devices", "64", "--backend", "cpu"]
                                  + (["--pipeline"] if pipeline else []), a.out)
                    for f in s["frames"][1:]:
                        t = f["times_ms"]
                        emit({"mesh": mesh, "size": size, "pipeline": pipeline, "frame": f["index"],
                              "decomposition": t["decomposition"], "plan_critical": t["plan_critical"],
                              "modelled_frame": sum(d["render_ms"] for d in f["devices"]) / 64,
                              "imbalance": f["virtual_load_imbalance"], "error": f["estimate_error"],
                              "warp": f["warp_ms"], "visibility": f["visibility_ms"]})
    elif a.what == "write":
        for rep in range(a.repeats):
            for fmt in ["png", "exr"]:
                for name, pray in builds.items():
                    s, wall, sizes = run(pray, ["--mesh", MESH["bracket"], "--size", "4096", "--frames", "3",
                                                "--stride", "2", "--backend", "cpu"], a.out, "w_%d." + fmt)
                    emit({"rep": rep, "fmt": fmt, "build": name,
                          "write_ms": [round(f["write_ms"]) for f in s["frames"]],
                          "frame_ms": [round(f["times_ms"]["total"]) for f in s["frames"]],
                          "bytes": sizes, "wall_s": round(wall, 2)})
    elif a.what == "animation":
        for rep in range(a.repeats):
            for out in [None, "a_%d.png"]:
                s, wall, _ = run(a.new, ["--mesh", MESH["bracket"], "--size", "4096", "--frames", "12",
                                         "--stride", "2", "--backend", "cpu"], a.out, out)
                emit({"rep": rep, "out": out, "wall_s": round(wall, 2),
                      "frames_s": round(sum(f["times_ms"]["total"] for f in s["frames"]) / 1e3, 2),
                      "write_ms": [round(f.get("write_ms", 0)) for f in s["frames"]]})
    else:
        for rep in range(a.repeats):
            for name, pray in builds.items():
                for out in [None, "d_%d.png"]:
                    s, wall, _ = run(pray, DEMO + ["--frames", "12"], a.out, out)
                    emit({"rep": rep, "build": name, "out": out, "wall_s": round(wall, 2),
                          "frames_s": round(sum(f["times_ms"]["total"] for f in s["frames"]) / 1e3, 2)})
    return 0


if __name__ == "__main__":
    sys.exit(main())
