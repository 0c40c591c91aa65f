"""pray: volume rendering of unstructured tetrahedral meshes, from Python.

The same renderer as the ``pray`` command line, called from a script or a
notebook: a mesh is built once (:class:`Mesh`) from a file, NumPy arrays, a
``meshio.Mesh``, a ``pyvista`` data set or a ``vtkUnstructuredGrid``, and
each :func:`render` returns an ``(h, w, 4)`` float32 RGBA image (linear,
premultiplied, row 0 at the top), bit for bit what ``pray render ... --out
x.exr`` writes for the same mesh, options and camera.

    import pray
    mesh = pray.Mesh("part.vtu", field="temperature")
    image = pray.render(mesh, size=(800, 600), tf="fire", density=2)
    pray.save(image, "part.png")

The options of :func:`render` are those of ``pray render --help``, in
snake_case (``step_cap=`` for ``--step-cap``); :func:`options` lists them.
Bad input raises :class:`InputError` (a ``ValueError``) with the CLI's
one-line message; Ctrl-C stops a render between tiles.
"""

from ._pray import InputError, version as __version__
from ._mesh import Mesh, scene, series
from ._render import options, read_image, render, save

__all__ = ["InputError", "Mesh", "options", "read_image", "render", "save", "scene", "series"]
