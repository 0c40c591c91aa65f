#!/usr/bin/env python3
"""Renders one mesh with one VTK unstructured-grid volume mapper, pray's camera and transfer
function (tools/peers/view.py), and prints one JSON line: load and per-frame render times and
where the image went.  Run by run_peers.py under Xvfb (DISPLAY set), one process per render.

    vtk_render.py --mesh M.vtk --mapper bunyk|bunyk-partial|zsweep|pt --width W --height H
                  --rotate RX,RY,RZ --tf TF --density K --threads T --repeats N --out IMG.npy
                  [--camera JSON]   (an explicit vtkCamera: tools/peers/camera_compare.py)

Timing: wall time of vtkRenderWindow::Render() per frame, a warm-up frame first (it builds the
mapper's data structures), then --repeats frames of the same view; the image is the last frame,
read back as RGBA bytes (background black, so RGB = colour composited over black).
"""
import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from view import load_tf, pray_camera, vtk_opacity  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mesh", required=True)
    ap.add_argument("--mapper", required=True)
    ap.add_argument("--width", type=int, required=True)
    ap.add_argument("--height", type=int, required=True)
    ap.add_argument("--rotate", default="0,0,0")
    ap.add_argument("--tf", default="rainbow")
    ap.add_argument("--density", type=float, default=1.0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", required=True)
    ap.add_argument("--camera", help="JSON vtkCamera instead of pray's fitted view (--rotate): "
                    "position, focal_point, view_up, view_angle, parallel_scale, parallel")
    a = ap.parse_args()

    import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (registers the OpenGL factories)
    import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonCore import vtkMultiThreader, vtkVersion
    from vtkmodules.vtkIOLegacy import vtkUnstructuredGridReader
    from vtkmodules.vtkRenderingCore import (vtkColorTransferFunction, vtkRenderer,
                                             vtkRenderWindow, vtkVolume, vtkVolumeProperty,
                                             vtkWindowToImageFilter)
    from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
    from vtkmodules.vtkRenderingVolume import (vtkProjectedTetrahedraMapper,
                                               vtkUnstructuredGridPartialPreIntegration,
                                               vtkUnstructuredGridVolumeRayCastMapper,
                                               vtkUnstructuredGridVolumeZSweepMapper)

    result = {"mapper": a.mapper, "vtk": vtkVersion.GetVTKVersion(), "threads": a.threads}
    vtkMultiThreader.SetGlobalMaximumNumberOfThreads(a.threads)
    t0 = time.perf_counter()
    reader = vtkUnstructuredGridReader()
    reader.SetFileName(a.mesh)
    reader.Update()
    grid = reader.GetOutput()
    result["load_s"] = time.perf_counter() - t0
    scalars = grid.GetPointData().GetScalars()
    if scalars is None:
        raise SystemExit("no point scalars in " + a.mesh)
    lo, hi = scalars.GetRange()
    from vtkmodules.util.numpy_support import vtk_to_numpy as v2n
    pts = v2n(grid.GetPoints().GetData())
    W, H = a.width, a.height
    cam = pray_camera(pts, [float(v) for v in a.rotate.split(",")], W, H)

    d, tf = vtk_opacity(load_tf(a.tf), a.density)
    ctf, otf = vtkColorTransferFunction(), vtkPiecewiseFunction()
    ctf.SetColorSpaceToRGB()
    span = hi - lo if hi > lo else 1.0
    for s, r, g, b, o in tf:
        ctf.AddRGBPoint(lo + s * span, r, g, b)
        otf.AddPoint(lo + s * span, o)
    prop = vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(otf)
    prop.SetScalarOpacityUnitDistance(d)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()
    result["unit_distance"] = d

    if a.mapper in ("bunyk", "bunyk-partial"):
        mapper = vtkUnstructuredGridVolumeRayCastMapper()
        mapper.SetNumberOfThreads(a.threads)
        if a.mapper == "bunyk-partial":
            mapper.SetRayIntegrator(vtkUnstructuredGridPartialPreIntegration())
        mapper.SetAutoAdjustSampleDistances(0)
        mapper.SetImageSampleDistance(1.0)
    elif a.mapper == "zsweep":
        mapper = vtkUnstructuredGridVolumeZSweepMapper()  # single-threaded by design
        mapper.SetAutoAdjustSampleDistances(0)
        mapper.SetImageSampleDistance(1.0)
        result["threads"] = 1
    elif a.mapper == "pt":
        mapper = vtkProjectedTetrahedraMapper()  # the factory gives the OpenGL one
        result["threads"] = int(os.environ.get("LP_NUM_THREADS", "0")) or "llvmpipe default"
    else:
        raise SystemExit("unknown mapper " + a.mapper)
    result["class"] = mapper.GetClassName()
    mapper.SetInputData(grid)
    vol = vtkVolume()
    vol.SetMapper(mapper)
    vol.SetProperty(prop)
    ren = vtkRenderer()
    ren.AddVolume(vol)
    ren.SetBackground(0, 0, 0)
    win = vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetAlphaBitPlanes(1)
    win.SetMultiSamples(0)
    win.AddRenderer(ren)
    win.SetSize(W, H)
    camera = ren.GetActiveCamera()
    if a.camera:  # pray's --camera-* options, with vtkCamera's meaning
        c = json.loads(a.camera)
        camera.SetParallelProjection(1 if c["parallel"] else 0)
        camera.SetPosition(*c["position"])
        camera.SetFocalPoint(*c["focal_point"])
        camera.SetViewUp(*c["view_up"])
        camera.SetViewAngle(c["view_angle"])
        camera.SetParallelScale(c["parallel_scale"])
        ren.ResetCameraClippingRange()
        result["camera"] = c
    else:
        camera.ParallelProjectionOn()
        camera.SetFocalPoint(*cam["focal"])
        camera.SetPosition(*cam["position"])
        camera.SetViewUp(*cam["view_up"])
        camera.SetParallelScale(cam["parallel_scale"])
        camera.SetClippingRange(*cam["clip"])

    times = []
    for k in range(1 + a.repeats):
        t = time.perf_counter()
        win.Render()
        times.append(time.perf_counter() - t)
    result["warmup_s"] = times[0]
    result["frame_s"] = times[1:]
    grab = vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.SetInputBufferTypeToRGBA()
    grab.ReadFrontBufferOff()
    grab.Update()
    img = vtk_to_numpy(grab.GetOutput().GetPointData().GetScalars()).reshape(H, W, 4)[::-1]
    np.save(a.out, np.ascontiguousarray(img))
    result["image"] = a.out
    result["renderer"] = (win.ReportCapabilities() or "").split("\n")[:3]
    print(json.dumps(result))


if __name__ == "__main__":
    main()
