"""ParaView (pvbatch) side of tools/peers: one mesh, one unstructured-grid volume mapper, pray's
camera and transfer function.  Run symmetrically on every rank (sort-last: each rank renders
its part, IceT composites), e.g.

    mpirun -np 2 pvbatch --symmetric tools/peers/pv_render.py --mesh M.vtk \
        --mapper "Projected tetra" --width 1024 --height 1024 --rotate 20,30,0 \
        --tf tf.txt --density 1 --repeats 3 --out img.png --json out.json

--threads T caps VTK's vtkMultiThreader per rank (the Bunyk mapper's threads).  Timing: wall time
of Render(view) on rank 0 (the parallel render and the IceT composite), a warm-up frame first.
The data are read by the legacy reader (rank 0) and redistributed by ParaView's ordered
compositing for volume rendering.
"""
import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from view import load_tf, pray_camera, vtk_opacity  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mesh", required=True)
    ap.add_argument("--mapper", default="Projected tetra")
    ap.add_argument("--width", type=int, required=True)
    ap.add_argument("--height", type=int, required=True)
    ap.add_argument("--rotate", default="0,0,0")
    ap.add_argument("--tf", default="rainbow")
    ap.add_argument("--density", type=float, default=1.0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", required=True)
    ap.add_argument("--json", required=True)
    a = ap.parse_args()

    from vtkmodules.vtkCommonCore import vtkMultiThreader
    vtkMultiThreader.SetGlobalMaximumNumberOfThreads(a.threads)
    from paraview.simple import (GetColorTransferFunction, GetOpacityTransferFunction,
                                 LegacyVTKReader, Render, SaveScreenshot, Show, CreateView)
    from paraview.modules.vtkRemotingCore import vtkProcessModule
    from vtkmodules.numpy_interface import dataset_adapter as dsa  # noqa: F401

    pm = vtkProcessModule.GetProcessModule()
    rank, nranks = pm.GetPartitionId(), pm.GetNumberOfLocalPartitions()
    result = {"mapper": a.mapper, "ranks": nranks, "threads_per_rank": a.threads}
    t0 = time.perf_counter()
    reader = LegacyVTKReader(FileNames=[a.mesh])
    reader.UpdatePipeline()
    result["load_s"] = time.perf_counter() - t0
    # pray's camera and the scalar range come from the file itself (every rank reads it with
    # VTK's reader: in symmetric mode a rank's data information is its own piece only).
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOLegacy import vtkUnstructuredGridReader
    whole = vtkUnstructuredGridReader()
    whole.SetFileName(a.mesh)
    whole.Update()
    grid = whole.GetOutput()
    name = grid.GetPointData().GetScalars().GetName()
    lo, hi = grid.GetPointData().GetScalars().GetRange()
    pts = vtk_to_numpy(grid.GetPoints().GetData())
    bounds = grid.GetBounds()
    W, H = a.width, a.height
    cam = pray_camera(pts, [float(v) for v in a.rotate.split(",")], W, H)
    d, tf = vtk_opacity(load_tf(a.tf), a.density)

    view = CreateView("RenderView")
    view.ViewSize = [W, H]
    view.OrientationAxesVisibility = 0
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    view.Background = [0, 0, 0]
    disp = Show(reader, view)
    disp.SetRepresentationType("Volume")
    disp.ColorArrayName = ["POINTS", name]
    disp.SelectMapper = a.mapper
    span = hi - lo if hi > lo else 1.0
    lut = GetColorTransferFunction(name)
    lut.ColorSpace = "RGB"
    lut.AutomaticRescaleRangeMode = "Never"
    lut.RGBPoints = [v for s, r, g, b, o in tf for v in (lo + s * span, r, g, b)]
    pwf = GetOpacityTransferFunction(name)
    pwf.Points = [v for s, r, g, b, o in tf for v in (lo + s * span, o, 0.5, 0.0)]
    disp.LookupTable = lut
    disp.ScalarOpacityFunction = pwf
    disp.ScalarOpacityUnitDistance = d
    view.CameraParallelProjection = 1
    view.CameraFocalPoint = cam["focal"]
    view.CameraPosition = cam["position"]
    view.CameraViewUp = cam["view_up"]
    view.CameraParallelScale = cam["parallel_scale"]

    times = []
    for k in range(1 + a.repeats):
        t = time.perf_counter()
        Render(view)
        times.append(time.perf_counter() - t)
    result["warmup_s"] = times[0]
    result["frame_s"] = times[1:]
    result["unit_distance"] = d
    result["bounds"] = list(bounds)
    SaveScreenshot(a.out, view, ImageResolution=[W, H], TransparentBackground=0)
    if rank == 0:
        with open(a.json, "w") as f:
            json.dump(result, f)


if __name__ == "__main__":
    main()
