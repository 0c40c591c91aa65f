#!/usr/bin/env python3
"""pray's picture beside ParaView's of the same data: the README's example.

The delta-wing dataset (datasets/generate.py, delta-small: 96,768 tets, the
flow speed), volume-rendered by ParaView (pvbatch, offscreen) with the
Cool to Warm preset, an opacity ramp over the upper part of the speed range,
ParaView's default scalar opacity unit distance and a parallel camera; the
colour map and opacity ParaView uses are exported from it as JSON (its
"Export" format) and pray renders that JSON with the same camera.  Writes

  docs/images/delta_pray.png, docs/images/delta_paraview.png   (with legends)
  docs/benchmarks/paraview/compare.json                        (the images
      without legends compared by `pray compare`, per ParaView mapper)

ParaView is a study tool here, not a dependency of pray: on Debian 12
  apt-get install paraview python3-paraview xvfb
(python3-paraview conflicts with python3-vtk9; `apt-get download
python3-paraview && dpkg-deb -x python3-paraview_*.deb DIR` and
PARAVIEW_PYTHONPATH=DIR/usr/lib/python3/dist-packages avoid installing it).
Run from the repository root after building:
  python3 tools/paraview_compare.py [--pray build/pray]
"""
import argparse
import json
import os
import subprocess
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
WIDTH, HEIGHT = 480, 360
CAMERA = {"position": [-2.0, -2.5, 3.0], "focal_point": [0.95, 0.0, 0.2],
          "view_up": [0.0, 0.0, 1.0], "parallel_scale": 1.15}
FIELD = "speed"
# Opacity per unit distance: 0 below 1.15 (the free stream and the wake),
# then a ramp to 0.8 at the fastest (the leading-edge vortices' cores).
OPACITY_START, OPACITY_TOP = 1.15, 0.8
MAPPERS = ["Projected tetra", "Bunyk ray cast", "Z sweep"]


def paraview(args):
    """Under pvbatch: ParaView's images and its exported colour map."""
    from paraview import servermanager
    from paraview.simple import (ColorBy, CreateView, GetColorTransferFunction,
                                 GetOpacityTransferFunction, LegacyVTKReader,
                                 SaveScreenshot, Show)
    reader = LegacyVTKReader(FileNames=[args.mesh])
    reader.UpdatePipeline()
    lo, hi = reader.PointData[FIELD].GetRange()
    view = CreateView("RenderView")
    view.ViewSize = [WIDTH, HEIGHT]
    view.OrientationAxesVisibility = 0
    view.UseColorPaletteForBackground = 0
    view.Background = [0.0, 0.0, 0.0]
    shown = Show(reader, view)
    ColorBy(shown, ("POINTS", FIELD))
    shown.SetRepresentationType("Volume")
    lut = GetColorTransferFunction(FIELD)
    lut.ApplyPreset("Cool to Warm", True)
    lut.RescaleTransferFunction(lo, hi)
    opacity = GetOpacityTransferFunction(FIELD)
    opacity.Points = [lo, 0.0, 0.5, 0.0, OPACITY_START, 0.0, 0.5, 0.0, hi, OPACITY_TOP, 0.5, 0.0]
    view.CameraPosition = CAMERA["position"]
    view.CameraFocalPoint = CAMERA["focal_point"]
    view.CameraViewUp = CAMERA["view_up"]
    view.CameraParallelProjection = 1
    view.CameraParallelScale = CAMERA["parallel_scale"]
    facts = {"paraview_unit_distance": shown.ScalarOpacityUnitDistance, "range": [lo, hi]}
    for mapper in MAPPERS:
        shown.SelectMapper = mapper
        SaveScreenshot(os.path.join(args.work, "paraview_%s.png" % mapper.replace(" ", "_")),
                       view, ImageResolution=[WIDTH, HEIGHT])
    shown.SelectMapper = MAPPERS[0]  # ParaView's default for unstructured grids
    shown.SetScalarBarVisibility(view, True)
    SaveScreenshot(args.paraview_png, view, ImageResolution=[WIDTH, HEIGHT])
    servermanager.vtkSMTransferFunctionProxy.ExportTransferFunction(
        lut.SMProxy, opacity.SMProxy, "delta speed", os.path.join(args.work, "delta_speed.json"))
    with open(os.path.join(args.work, "paraview.json"), "w") as f:
        json.dump(facts, f)


def run_paraview(args):
    env = dict(os.environ)
    if os.environ.get("PARAVIEW_PYTHONPATH"):
        env["PYTHONPATH"] = os.environ["PARAVIEW_PYTHONPATH"]
    cmd = ["xvfb-run", "-a", "pvbatch", os.path.abspath(__file__), "--paraview",
           "--mesh", args.mesh, "--work", args.work, "--paraview-png", args.paraview_png]
    # The X server under xvfb-run now and then is not up in time: try again.
    for attempt in range(5):
        r = subprocess.run(cmd, env=env, capture_output=True, text=True)
        if r.returncode == 0:
            return
    sys.exit("pvbatch failed:\n" + r.stderr[-2000:])


def pray_render(args, tf, out, legend):
    camera = ["--camera-position", ",".join(map(str, CAMERA["position"])),
              "--camera-focal-point", ",".join(map(str, CAMERA["focal_point"])),
              "--camera-view-up", ",".join(map(str, CAMERA["view_up"])),
              "--camera-parallel-scale", str(CAMERA["parallel_scale"])]
    stats = os.path.join(args.work, os.path.basename(out) + ".json")
    subprocess.run([args.pray, "render", "--mesh", args.mesh, "--size", f"{WIDTH}x{HEIGHT}",
                    "--tf", tf, "--quiet", "--out", out, "--stats", stats] + camera +
                   (["--legend"] if legend else []), check=True)
    with open(stats) as f:
        return json.load(f)["config"]["opacity_unit_distance"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pray", default=os.path.join(ROOT, "build", "pray"))
    ap.add_argument("--mesh", default=os.path.join(ROOT, "out", "datasets", "delta-small.vtk"))
    ap.add_argument("--work", default=os.path.join(ROOT, "out", "paraview_compare"))
    ap.add_argument("--paraview", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--paraview-png",
                    default=os.path.join(ROOT, "docs", "images", "delta_paraview.png"))
    args = ap.parse_args()
    if args.paraview:
        return paraview(args)
    os.makedirs(args.work, exist_ok=True)
    if not os.path.exists(args.mesh):
        subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "datasets", "generate.py"),
                        "--size", "small", "--out", os.path.dirname(args.mesh), "delta"],
                       check=True)
    run_paraview(args)
    tf = os.path.join(args.work, "delta_speed.json")
    unit = pray_render(args, tf, os.path.join(ROOT, "docs", "images", "delta_pray.png"), True)
    plain = os.path.join(args.work, "pray.png")
    pray_render(args, tf, plain, False)
    with open(os.path.join(args.work, "paraview.json")) as f:
        facts = json.load(f)
    facts["pray_unit_distance"] = unit
    facts["compare"] = {}
    for mapper in MAPPERS:
        other = os.path.join(args.work, "paraview_%s.png" % mapper.replace(" ", "_"))
        r = subprocess.run([args.pray, "compare", plain, other], capture_output=True, text=True,
                           check=True)
        d = json.loads(r.stdout)
        facts["compare"][mapper] = {k: d[k] for k in ("rmse", "max_abs", "psnr")}
    facts["camera"], facts["size"] = CAMERA, [WIDTH, HEIGHT]
    facts["opacity"] = {"start": OPACITY_START, "top": OPACITY_TOP}
    out = os.path.join(ROOT, "docs", "benchmarks", "paraview", "compare.json")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w") as f:
        json.dump(facts, f, indent=1)
        f.write("\n")
    print(json.dumps(facts["compare"], indent=1))


if __name__ == "__main__":
    main()
