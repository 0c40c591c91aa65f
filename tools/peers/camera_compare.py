#!/usr/bin/env python3
"""pray against VTK from the same explicit camera: perspective and parallel views of
one mesh, given to pray as --camera-* options and to VTK as a vtkCamera (vtk_render.py
--camera), compared away from the silhouettes; and a .pvcc written by ParaView itself (pvbatch,
vtkSMCameraConfigurationWriter) for the same camera, which must give pray's image bitwise.

    /usr/bin/python3 tools/peers/camera_compare.py [--size 256] [--mappers bunyk,pt] [--quick]

Needs build/pray, ParaView's VTK (tools/peers/run.sh installs it), xvfb-run.  Writes
out/peers/camera/ (images, results.json) and, without --no-docs, the table between the camera
markers of docs/benchmarks/peers.md and docs/benchmarks/peers_camera.png.

Measures, per view and VTK mapper: RMSE of the RGB composited over black at the 8-bit level
(x 255) over the pixels both cover, away from the silhouettes (covered by both after a 2-pixel
erosion), the max there, and the share of pixels that one covers and the other does not
(outside a 1-pixel band around either silhouette).
"""
import argparse
import json
import os
import shlex
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
from exr import read_exr  # noqa: E402
from view import load_tf, write_tf  # noqa: E402

PY = "/usr/bin/python3"
VIEWS = [
    ("perspective", {"position": [2.6, 1.7, 3.3], "focal_point": [0.0, 0.0, 0.0],
                     "view_up": [0.0, 1.0, 0.0], "view_angle": 30.0, "parallel_scale": 1.4,
                     "parallel": False}),
    ("perspective-close", {"position": [0.6, 0.4, 2.4], "focal_point": [0.0, 0.0, -0.2],
                           "view_up": [0.1, 1.0, 0.0], "view_angle": 55.0, "parallel_scale": 1.4,
                           "parallel": False}),
    ("parallel", {"position": [2.6, 1.7, 3.3], "focal_point": [0.0, 0.0, 0.0],
                  "view_up": [0.0, 1.0, 0.0], "view_angle": 30.0, "parallel_scale": 1.4,
                  "parallel": True}),
]

PVCC_SCRIPT = r"""
import sys
from paraview.simple import CreateView
from paraview import servermanager as sm
from paraview.modules.vtkRemotingMisc import vtkSMCameraConfigurationWriter
import json
c = json.loads(%(camera)r)
v = CreateView("RenderView")
v.ViewSize = [%(size)d, %(size)d]
v.CameraPosition = c["position"]
v.CameraFocalPoint = c["focal_point"]
v.CameraViewUp = c["view_up"]
v.CameraViewAngle = c["view_angle"]
v.CameraParallelScale = c["parallel_scale"]
v.CameraParallelProjection = 1 if c["parallel"] else 0
w = vtkSMCameraConfigurationWriter()
w.SetRenderViewProxy(v.SMProxy)
if not w.WriteConfiguration(%(path)r):
    sys.exit("pvbatch: cannot write " + %(path)r)
"""


def run(cmd, env=None):
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=900)
    if p.returncode != 0:
        raise SystemExit("failed (%d): %s\n%s" % (p.returncode, " ".join(map(shlex.quote, cmd)),
                                                  (p.stderr or p.stdout)[-2000:]))
    return p.stdout


def camera_args(c):
    v = lambda x: ",".join("%.17g" % t for t in x)  # noqa: E731
    args = ["--camera-position", v(c["position"]), "--camera-focal-point", v(c["focal_point"]),
            "--camera-view-up", v(c["view_up"])]
    if c["parallel"]:
        return args + ["--camera-parallel-scale", "%.17g" % c["parallel_scale"]]
    return args + ["--camera-view-angle", "%.17g" % c["view_angle"]]


def over_black(img):
    if img.dtype == np.uint8:
        img = img.astype(np.float64) / 255.0
    return np.clip(np.asarray(img, dtype=np.float64)[..., :3], 0, 1)


def erode(mask, r):
    out = mask.copy()
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            out &= np.roll(np.roll(mask, dy, 0), dx, 1)
    return out


def compare(pray_rgb, vtk_rgb):
    a = pray_rgb.max(axis=2) > 2 / 255.0
    b = vtk_rgb.max(axis=2) > 2 / 255.0
    inner = erode(a & b, 2)
    d = (pray_rgb - vtk_rgb)[inner] * 255.0
    band = (a ^ erode(a, 1)) | (b ^ erode(b, 1))
    differ = (a != b) & ~band
    return {"rmse_8bit": float(np.sqrt((d ** 2).mean())) if d.size else None,
            "max_8bit": float(np.abs(d).max()) if d.size else None,
            "compared_pixels": int(inner.sum()),
            "coverage_differs": float(differ.sum() / max(1, (a | b).sum()))}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--cube", type=int, default=24, help="cells per axis of the cube data set")
    ap.add_argument("--mappers", default="bunyk,pt")
    ap.add_argument("--tf", default="rainbow")
    ap.add_argument("--density", type=float, default=1.0)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "peers", "camera"))
    ap.add_argument("--no-docs", action="store_true")
    ap.add_argument("--quick", action="store_true", help="128 px, bunyk only")
    a = ap.parse_args()
    if a.quick:
        a.size, a.mappers = 128, "bunyk"
    os.makedirs(a.out, exist_ok=True)
    pray = os.path.join(ROOT, "build", "pray")
    run([PY, os.path.join(ROOT, "datasets", "generate.py"), "--cube", str(a.cube), "cube"])
    mesh = os.path.join(ROOT, "out", "datasets", "cube-%d.vtk" % a.cube)
    tf = os.path.join(a.out, "tf.txt")
    write_tf(load_tf(a.tf), tf)
    common = ["render", "--mesh", mesh, "--size", str(a.size), "--tf", tf, "--density",
              str(a.density), "--opacity-unit-distance", "1", "--backend", "cpu", "--quiet"]
    results = []
    images = []
    for name, cam in VIEWS:
        img = os.path.join(a.out, "%s_pray.exr" % name)
        stats = os.path.join(a.out, "%s_pray.json" % name)
        run([pray] + common + camera_args(cam) + ["--out", img, "--stats", stats])
        pray_rgb = over_black(read_exr(img))
        f0 = json.load(open(stats))["frames"][0]
        row = {"view": name, "camera": cam, "lost_rays": f0["lost_rays"], "rays": f0["rays"]}
        # the same camera as ParaView writes it
        pvcc = os.path.join(a.out, "%s.pvcc" % name)
        script = os.path.join(a.out, "%s_pvcc.py" % name)
        with open(script, "w") as f:
            f.write(PVCC_SCRIPT % {"camera": json.dumps(cam), "size": a.size, "path": pvcc})
        run(["xvfb-run", "-a", "pvbatch", script])
        img_file = os.path.join(a.out, "%s_pray_pvcc.exr" % name)
        run([pray] + common + ["--camera", pvcc, "--out", img_file])
        row["pvcc_bitwise_equal"] = open(img, "rb").read() == open(img_file, "rb").read()
        shots = [("pray", pray_rgb)]
        for mapper in [m for m in a.mappers.split(",") if m]:
            npy = os.path.join(a.out, "%s_vtk-%s.npy" % (name, mapper))
            out = run(["xvfb-run", "-a", PY, os.path.join(HERE, "vtk_render.py"), "--mesh", mesh,
                       "--mapper", mapper, "--width", str(a.size), "--height", str(a.size),
                       "--tf", tf, "--density", str(a.density), "--repeats", "0", "--out", npy,
                       "--camera", json.dumps(cam)])
            info = json.loads(out.strip().splitlines()[-1])
            vtk_rgb = over_black(np.load(npy))
            row["vtk-" + mapper] = dict(compare(pray_rgb, vtk_rgb), vtk=info.get("vtk"),
                                        cls=info.get("class"))
            shots.append(("VTK " + mapper, vtk_rgb))
        results.append(row)
        images.append((name, shots))
        print(json.dumps(row))
    json.dump({"size": a.size, "mesh": mesh, "tf": a.tf, "results": results},
              open(os.path.join(a.out, "results.json"), "w"), indent=1)
    if a.no_docs:
        return
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    cols = max(len(s) for _, s in images)
    fig, ax = plt.subplots(len(images), cols, figsize=(3 * cols, 3 * len(images)), squeeze=False)
    for r, (name, shots) in enumerate(images):
        for c in range(cols):
            ax[r][c].axis("off")
            if c < len(shots):
                ax[r][c].imshow(shots[c][1])
                ax[r][c].set_title("%s: %s" % (name, shots[c][0]), fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(ROOT, "docs", "benchmarks", "peers_camera.png"), dpi=80)
    lines = ["| view | renderer | RMSE (8-bit) | max (8-bit) | pixels compared | "
             "coverage differs | .pvcc = options |", "|---|---|---|---|---|---|---|"]
    for row in results:
        for key in [k for k in row if k.startswith("vtk-")]:
            m = row[key]
            lines.append("| %s | %s (%s, VTK %s) | %.2f | %.1f | %d | %.4f | %s |" % (
                row["view"], key, m["cls"], m["vtk"], m["rmse_8bit"] or float("nan"),
                m["max_8bit"] or float("nan"), m["compared_pixels"], m["coverage_differs"],
                "yes" if row["pvcc_bitwise_equal"] else "NO"))
    table = "\n".join(lines)
    md = os.path.join(ROOT, "docs", "benchmarks", "peers.md")
    text = open(md).read()
    begin, end = "<!-- camera: begin -->", "<!-- camera: end -->"
    block = (begin + "\n" + "cube-%d (%d x %d), `%s` transfer function, pray `--backend cpu`; "
             "made by `tools/peers/camera_compare.py`.  Each camera goes to pray as "
             "`--camera-*` options and to VTK as the same vtkCamera; RMSE and max are of the RGB "
             "over black (x 255) where both cover the pixel, 2 pixels away from either "
             "silhouette; \"coverage differs\" is the share of covered pixels that only one "
             "covers, a pixel band at the silhouettes left out; \".pvcc = options\": the .pvcc "
             "ParaView (pvbatch) writes for the camera renders bitwise what the options render.  "
             "The Bunyk maxima are its dark seams along shared edges (the column in the "
             "images); the projected tetrahedra agree to about one 8-bit level.\n\n"
             % (a.cube, a.size, a.size, a.tf) +
             table + "\n\n![pray and VTK from the same cameras](peers_camera.png)\n" + end)
    if begin in text:
        text = text[:text.index(begin)] + block + text[text.index(end) + len(end):]
    else:
        text = text.rstrip() + "\n\n## The same explicit camera\n\n" + block + "\n"
    open(md, "w").write(text)


if __name__ == "__main__":
    main()
