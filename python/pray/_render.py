"""render(), save() and read_image()."""

import os

from . import _pray
from ._camera import camera_arguments
from ._mesh import MESH_OPTIONS_DOC, Mesh
from ._options import (ALIASES, ELSEWHERE, MESH_OPTIONS, cli_arguments, default_tf,
                       option_names, size_arguments)


def options():
    """The keyword options of :func:`render`: those of ``pray render --help``
    in snake_case, and pyvista's names for some of them (cmap, clim)."""
    return sorted((set(option_names()) - set(ELSEWHERE)) | set(ALIASES) |
                  {"size", "camera", "frame"})


def render(mesh, field=None, size=None, camera=None, tf=None, tolerance=None, backend=None,
           frame=0, **options):
    """The image of a mesh: an ``(h, w, 4)`` float32 RGBA array (linear,
    premultiplied alpha, row 0 at the top), bit for bit the EXR that ``pray
    render`` writes for the same mesh, options and camera.

    ``mesh``: a :class:`Mesh` (built once, reused: an orbit or a sweep of
    options renders without loading or building again), or anything
    :class:`Mesh` takes, built for this call with ``field`` and the mesh
    options (``cell_to_point``, ``range``/``clim``, ``repair``); pyvista's
    ``scalars`` names the field too.
    ``size``: (width, height) or one side (default 512 x 512).
    ``camera``: None (the mesh fitted orthographically, turned by
    ``rotate=(rx, ry, rz)``), a .pvcc path, a dict of vtkCamera fields
    (position, focal_point, view_up, view_angle, parallel_scale,
    parallel_projection), a pyvista camera or camera position, a vtkCamera.
    ``tf`` (pyvista's ``cmap``): a transfer function preset or file (default:
    viridis where pray has that preset, else the CLI's default).
    ``frame``: frame F of the CLI's animation path, ``stride`` degrees a
    frame (the fitted view about y, a camera about its view up).
    Other options: any of ``pray render --help`` in snake_case
    (``density=2``, ``tiles="regular:8"``, ``devices=2``,
    ``precision="double"``, ``integrator="exact"``, ``background=(1, 1, 1)``,
    ``cull=False``, ...); None leaves the CLI's default.

    Consecutive calls on one Mesh with the same options but for the view go
    on from the last frame's backend and plan, as the CLI's frames do.  The
    GIL is released while the frame renders; Ctrl-C stops it between tiles
    (KeyboardInterrupt).  Raises :class:`pray.InputError` (a ValueError) with
    the CLI's one-line message for bad options or input.
    """
    build = {k: options.pop(k) for k in list(options) if ALIASES.get(k, k) in MESH_OPTIONS}
    if "scalars" in build:  # pyvista's name
        if field is not None:
            raise TypeError("field= and scalars= are the same option: give one")
        field = build.pop("scalars")
    if field is not None:
        build["field"] = field
    if isinstance(mesh, Mesh):
        _check_built_with(mesh, build)
    else:
        mesh = Mesh(mesh, **build)
    if tf is None and "cmap" not in options:
        tf = default_tf()
    args = size_arguments(size) + camera_arguments(camera)
    args += cli_arguments({"tf": tf, "tolerance": tolerance, "backend": backend, **options})
    if not isinstance(frame, int) or isinstance(frame, bool):
        raise TypeError(f"frame={frame!r}: an integer")
    return mesh._core.render(args, frame)


def _check_built_with(mesh, build):
    """A Mesh's build options cannot change per render: say what to do instead."""
    info = mesh._core.info()
    for key, value in build.items():
        if value is None:
            continue
        name = ALIASES.get(key, key)
        if name in ("cell_to_point", "repair") and not value:
            continue  # the CLI's default: nothing asked
        if name == "field" and value in (info["field"], info["field_asked"]):
            continue
        if name == "range" and info["range"] is not None and tuple(map(float, value)) == \
                tuple(info["range"]):
            continue
        raise ValueError(f"{key}={value!r}: {MESH_OPTIONS_DOC[name]}")


def save(image, path, *, background=(0, 0, 0), half=False):
    """Writes an ``(h, w, 4)`` image (as render() returns it) by the path's
    extension: .exr (float RGBA; ``half=True``: 16-bit), .png or .ppm (8-bit,
    composited over ``background``), through the CLI's writers."""
    _pray.save(image, os.fspath(path), [float(c) for c in background], bool(half))


def read_image(path):
    """An .exr, .png or .ppm file as an ``(h, w, 4)`` float32 array."""
    return _pray.read_image(os.fspath(path))
