"""Cameras written as ``pray render``'s camera options.

A camera is what VTK's vtkCamera holds (position, focal point, view up, the
vertical view angle of a perspective view or the half height of a parallel
one); the fields not given take ``vtkRenderer::ResetCamera``'s values for
the mesh, as on the command line.  Accepted: None (the fitted orthographic
view, turned by ``rotate=``), a ``.pvcc`` path (ParaView's "Save Camera"), a
dict of vtkCamera's names, a pyvista ``Camera`` or ``Plotter``, a pyvista
camera position (``[position, focal_point, view_up]``) or a ``vtkCamera``.
"""

import os

from ._options import number

FIELDS = ("position", "focal_point", "view_up", "view_angle", "parallel_scale",
          "parallel_projection")
# pyvista's and VTK's other spellings of the fields.
SPELLINGS = {"up": "view_up", "viewup": "view_up", "focalpoint": "focal_point",
             "focus": "focal_point"}


def _triple(name, value):
    try:
        items = [float(v) for v in value]
    except TypeError:
        raise TypeError(f"camera {name}: three numbers (x, y, z), not {value!r}")
    if len(items) != 3:
        raise TypeError(f"camera {name}: three numbers (x, y, z), not {value!r}")
    return ",".join(number(v) for v in items)


def _vtk_fields(camera):
    """The fields of a vtkCamera."""
    return {
        "position": camera.GetPosition(),
        "focal_point": camera.GetFocalPoint(),
        "view_up": camera.GetViewUp(),
        "view_angle": camera.GetViewAngle(),
        "parallel_scale": camera.GetParallelScale(),
        "parallel_projection": bool(camera.GetParallelProjection()),
    }


def camera_fields(camera):
    """A dict of vtkCamera's fields from any of the accepted kinds."""
    if isinstance(camera, dict):
        fields = {}
        for key, value in camera.items():
            name = SPELLINGS.get(key.lower(), key)
            if name not in FIELDS:
                raise TypeError(f"camera: unknown field {key!r} (vtkCamera's: {', '.join(FIELDS)})")
            fields[name] = value
        return fields
    plotter_camera = getattr(camera, "camera", None)  # a pyvista Plotter
    if plotter_camera is not None and hasattr(camera, "render"):
        camera = plotter_camera
    if hasattr(camera, "GetPosition") and hasattr(camera, "GetViewAngle"):
        return _vtk_fields(camera)  # vtkCamera, and pyvista.Camera (a vtkCamera)
    if isinstance(camera, (list, tuple)) and len(camera) == 3 and all(
            hasattr(v, "__len__") and len(v) == 3 for v in camera):
        position, focal_point, view_up = camera  # pyvista's camera_position
        return {"position": position, "focal_point": focal_point, "view_up": view_up}
    raise TypeError(f"camera: {type(camera).__name__} is not a camera (None, a .pvcc path, a "
                    "dict of vtkCamera fields, a pyvista Camera or camera position, a vtkCamera)")


def camera_arguments(camera):
    """The `pray render` arguments of a camera."""
    if camera is None:
        return []
    if isinstance(camera, (str, os.PathLike)):
        return ["--camera", os.fspath(camera)]
    fields = camera_fields(camera)
    parallel = fields.get("parallel_projection")
    if parallel is not None:
        # The projection decides which of the two is the view's size.
        if parallel:
            fields.pop("view_angle", None)
            if fields.get("parallel_scale") is None:
                raise TypeError("camera: parallel_projection=True needs parallel_scale "
                                "(half the view's height in world units)")
        else:
            fields.pop("parallel_scale", None)
    args = []
    for name in ("position", "focal_point", "view_up"):
        if fields.get(name) is not None:
            args += ["--camera-" + name.replace("_", "-"), _triple(name, fields[name])]
    for name in ("view_angle", "parallel_scale"):
        if fields.get(name) is not None:
            args += ["--camera-" + name.replace("_", "-"), number(fields[name])]
    return args
