"""Meshes: built once, rendered many times.

A :class:`Mesh` is pray's render-ready tetrahedral mesh (hexahedra, wedges
and pyramids split into tetrahedra as the file loaders split them), built
from

* a path: everything ``pray render --mesh`` reads (.vtu, .pvtu, .vtk, .off,
  TetGen .node/.ele); a time series (.pvd, ``run_%04d.vtu``) through
  :func:`series`;
* NumPy arrays (:meth:`Mesh.from_arrays`): points, cells and cell types,
  point or cell arrays;
* a ``meshio.Mesh``, a ``pyvista`` data set, or a VTK data set
  (``vtkUnstructuredGrid``; others are converted by vtkAppendFilter).

The conversions hand VTK's unstructured-grid arrays to the same cell split
and field choice as the .vtu loader, so a grid in memory renders as the
same grid in a file does.  Neither meshio, pyvista nor VTK is needed unless
its objects are given.
"""

import builtins
import os

import numpy as np

from . import _pray
from ._options import cli_arguments

# VTK cell type codes of meshio's cell type names, for a meshio without its
# own table (meshio._vtk_common) and the node order meshio stores wedges in.
_MESHIO_VTK_TYPES = {
    "vertex": 1, "line": 3, "triangle": 5, "polygon": 7, "pixel": 8, "quad": 9, "tetra": 10,
    "hexahedron": 12, "wedge": 13, "pyramid": 14, "line3": 21, "triangle6": 22, "quad8": 23,
    "tetra10": 24, "hexahedron20": 25, "wedge15": 26, "pyramid13": 27, "quad9": 28,
    "hexahedron27": 29,
}
_MESHIO_WEDGE_ORDER = [0, 2, 1, 3, 5, 4]  # gmsh's prism order to VTK's wedge


# What to do instead of changing a build option of a Mesh in render().
MESH_OPTIONS_DOC = {
    "field": "this pray.Mesh was built for another field: pray.Mesh(source, field=...) builds "
    "one for it, mesh.set_scalars(values) gives new values",
    "cell_to_point": "a build option: pray.Mesh(source, cell_to_point=True)",
    "range": "this pray.Mesh was built with another range: mesh.set_scalars(values, range=...) "
    "or pray.Mesh(source, range=...)",
    "repair": "a build option: pray.Mesh(source, repair=True)",
}


def _build_arguments(field, cell_to_point, range, repair, quiet):
    return cli_arguments({"field": field, "cell_to_point": cell_to_point, "range": range,
                          "repair": repair, "quiet": quiet})


def _data_arrays(items):
    """(name, float64 values or None when not numeric) for each named array."""
    out = []
    for name, values in items:
        a = np.asarray(values)
        if a.dtype.kind in "biuf":
            out.append((str(name), np.ascontiguousarray(a, dtype=np.float64)))
        else:
            out.append((str(name), None))
    return out


class _Grid:
    """VTK's unstructured grid layout of a mesh: what _pray.from_arrays takes."""

    def __init__(self, label, points, connectivity, offsets, types, point_data=(), cell_data=()):
        points = np.asarray(points, dtype=np.float64)
        if points.ndim == 2 and points.shape[1] == 2:  # planar points: z = 0
            points = np.hstack([points, np.zeros((len(points), 1))])
        self.label = label
        self.points = np.ascontiguousarray(points)
        self.connectivity = np.ascontiguousarray(connectivity, dtype=np.int64).ravel()
        self.offsets = np.ascontiguousarray(offsets, dtype=np.int64).ravel()
        self.types = np.ascontiguousarray(types, dtype=np.int64).ravel()
        self.point_data = _data_arrays(point_data)
        self.cell_data = _data_arrays(cell_data)


def _cells_of(cells, cell_types, label):
    """(connectivity, offsets, types) of cells given as arrays."""
    if isinstance(cells, tuple) and len(cells) == 2:  # (connectivity, offsets)
        connectivity, offsets = (np.asarray(c, dtype=np.int64).ravel() for c in cells)
        if cell_types is None:
            raise ValueError(f"{label}: cells as (connectivity, offsets) need cell_types")
        return connectivity, offsets, np.asarray(cell_types, dtype=np.int64).ravel()
    cells = np.asarray(cells)
    if cells.dtype.kind not in "iu":
        raise TypeError(f"{label}: cells: integer point ids, not {cells.dtype}")
    if cells.ndim == 2:  # one cell a row: tetrahedra (4 ids) or hexahedra (8)
        n, k = cells.shape
        if cell_types is None:
            by_corners = {4: 10, 8: 12, 6: 13, 5: 14}
            if k not in by_corners:
                raise ValueError(f"{label}: cells of {k} ids: give cell_types (VTK codes)")
            cell_types = np.full(n, by_corners[k])
        offsets = np.arange(n + 1, dtype=np.int64) * k
        return cells.astype(np.int64).ravel(), offsets, np.broadcast_to(
            np.asarray(cell_types, dtype=np.int64), (n,))
    if cells.ndim == 1:  # VTK's legacy layout: n, ids..., n, ids...
        if cell_types is None:
            raise ValueError(f"{label}: cells in VTK's [n, ids...] layout need cell_types")
        cells = cells.astype(np.int64)
        types = np.asarray(cell_types, dtype=np.int64).ravel()
        sizes = np.empty(len(types), dtype=np.int64)
        at = 0
        for c in builtins.range(len(types)):
            if at >= len(cells):
                raise ValueError(f"{label}: cells: {c} cells in the array, {len(types)} types")
            sizes[c] = cells[at]
            at += int(cells[at]) + 1
        if at != len(cells):
            raise ValueError(f"{label}: cells: the array does not end with its last cell")
        offsets = np.concatenate([[0], np.cumsum(sizes)])
        keep = np.ones(len(cells), dtype=bool)
        keep[offsets[:-1] + np.arange(len(types))] = False
        return cells[keep], offsets, types
    raise TypeError(f"{label}: cells: an (n, k) array, VTK's flat [n, ids...] array or "
                    "(connectivity, offsets)")


def _from_meshio(mesh):
    try:
        from meshio._vtk_common import meshio_to_vtk_order, meshio_to_vtk_type
    except ImportError:  # another meshio: the table above
        meshio_to_vtk_type = _MESHIO_VTK_TYPES

        def meshio_to_vtk_order(name, dtype=int):
            return np.array(_MESHIO_WEDGE_ORDER, dtype=dtype) if name == "wedge" else None
    connectivity, offsets, types = [], [np.zeros(1, dtype=np.int64)], []
    total = 0
    for block in mesh.cells:
        name = block.type
        if name not in meshio_to_vtk_type:
            raise _pray.InputError(f"meshio.Mesh: cell type '{name}' has no VTK cell type")
        data = np.asarray(block.data, dtype=np.int64)
        if data.ndim != 2:
            raise _pray.InputError(f"meshio.Mesh: cells of type '{name}' are not one a row")
        order = meshio_to_vtk_order(name, dtype=np.int64)
        if order is not None:
            data = data[:, order]
        connectivity.append(data.ravel())
        offsets.append(total + data.shape[1] * np.arange(1, len(data) + 1, dtype=np.int64))
        total += data.size
        types.append(np.full(len(data), meshio_to_vtk_type[name], dtype=np.int64))
    cell_data = [(name, np.concatenate([np.asarray(b) for b in blocks]))
                 for name, blocks in mesh.cell_data.items()]
    cat = (lambda parts, dtype: np.concatenate(parts) if parts else np.zeros(0, dtype))
    return _Grid("meshio.Mesh", mesh.points, cat(connectivity, np.int64), np.concatenate(offsets),
                 cat(types, np.int64), mesh.point_data.items(), cell_data)


def _vtk_array_items(data):
    """(name, values or a non-numeric marker) of a vtkPointData/vtkCellData."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    items = []
    for i in range(data.GetNumberOfArrays()):
        a = data.GetAbstractArray(i)
        name = a.GetName() or ""
        if a.IsA("vtkDataArray"):
            values = vtk_to_numpy(a)
        else:  # strings, variants: listed, never the scalar
            values = np.array(["?"] * a.GetNumberOfTuples())
        items.append((name, values))
    return items


def _cell_types_array(grid):
    """vtkUnstructuredGrid's cell types (GetCellTypes() from VTK 9.6, before
    that GetCellTypesArray(), now deprecated)."""
    try:
        types = grid.GetCellTypes()
        if types is not None and types.IsA("vtkDataArray"):
            return types
    except TypeError:  # the older GetCellTypes(vtkCellTypes*)
        pass
    return grid.GetCellTypesArray()


def _from_vtk(dataset, label):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    if not dataset.IsA("vtkUnstructuredGrid"):
        from vtkmodules.vtkFiltersCore import vtkAppendFilter
        append = vtkAppendFilter()
        append.AddInputData(dataset)
        append.Update()
        dataset = append.GetOutput()
    n = dataset.GetNumberOfPoints()
    points = vtk_to_numpy(dataset.GetPoints().GetData()) if n else np.zeros((0, 3))
    cells = dataset.GetCells()
    if cells is None or dataset.GetNumberOfCells() == 0:
        connectivity, offsets, types = np.zeros(0), np.zeros(1), np.zeros(0)
    else:
        connectivity = vtk_to_numpy(cells.GetConnectivityArray())
        offsets = vtk_to_numpy(cells.GetOffsetsArray())
        types = vtk_to_numpy(_cell_types_array(dataset))
    return _Grid(label, points, connectivity, offsets, types,
                 _vtk_array_items(dataset.GetPointData()), _vtk_array_items(dataset.GetCellData()))


def _grid_of(source):
    """The _Grid of an in-memory mesh, or None for anything else."""
    module = type(source).__module__ or ""
    if module.startswith("meshio") and hasattr(source, "cells") and hasattr(source, "points"):
        return _from_meshio(source)
    if module.startswith("pyvista"):
        # pyvista data sets are VTK objects: the same arrays as VTK's.
        return _from_vtk(source, f"pyvista.{type(source).__name__}")
    if hasattr(source, "IsA") and hasattr(source, "GetNumberOfPoints"):
        return _from_vtk(source, type(source).__name__)
    return None


class Mesh:
    """A tetrahedral mesh built once for any number of :func:`pray.render` calls.

    ``source`` is a path (anything ``pray render --mesh`` reads), a
    ``meshio.Mesh``, a pyvista data set or a VTK data set; NumPy arrays go
    through :meth:`from_arrays`.  ``field`` names the scalar (point data
    first, as ``--field``; None: the first one-component point array, else
    the first cell array), ``cell_to_point`` averages cell data onto the
    points, ``range=(lo, hi)`` (pyvista's ``clim``) is the scalar range the
    transfer function spans, ``repair`` drops or merges cells that would
    render wrongly, with a warning.  Raises :class:`pray.InputError` with the
    CLI's message for input it cannot trust.
    """

    def __init__(self, source, field=None, *, cell_to_point=False, range=None, clim=None,
                 repair=False, quiet=False):
        range = _range(range, clim)
        args = _build_arguments(field, cell_to_point, range, repair, quiet)
        if isinstance(source, Mesh):
            self._core = source._core
            return
        if isinstance(source, (str, os.PathLike)):
            self._core = _pray.load("--mesh", os.fspath(source), args)
            return
        grid = _grid_of(source)
        if grid is None:
            raise TypeError(f"pray.Mesh: {type(source).__name__} is not a mesh (a path, a "
                            "meshio.Mesh, a pyvista or VTK data set; arrays: Mesh.from_arrays)")
        self._core = _from_grid(grid, args)

    @classmethod
    def from_arrays(cls, points, cells, cell_types=None, point_data=None, cell_data=None,
                    field=None, *, cell_to_point=False, range=None, clim=None, repair=False,
                    quiet=False):
        """A mesh of NumPy arrays, in VTK's terms.

        ``points``: (n, 3) coordinates.  ``cells``: an (m, k) array of point
        ids, a cell a row (k = 4 tetrahedra, 8 hexahedra, 6 wedges, 5
        pyramids, in VTK's vertex order, unless ``cell_types`` says
        otherwise); or VTK's flat ``[k, id0, ..., k, ...]`` array with
        ``cell_types``; or a ``(connectivity, offsets)`` pair (offsets from 0,
        a cell count + 1) with ``cell_types``.  ``cell_types``: VTK cell type
        codes (10 tetra, 12 hexahedron, 13 wedge, 14 pyramid, ...).
        ``point_data``, ``cell_data``: dicts of name to values, one a point
        or one a cell, in the order given.
        """
        self = cls.__new__(cls)
        label = "arrays"
        connectivity, offsets, types = _cells_of(cells, cell_types, label)
        grid = _Grid(label, points, connectivity, offsets, types, (point_data or {}).items(),
                     (cell_data or {}).items())
        self._core = _from_grid(grid, _build_arguments(field, cell_to_point, _range(range, clim),
                                                       repair, quiet))
        return self

    def set_scalars(self, values, *, cells=False, range=None, clim=None, field=None):
        """New values of the scalar, one a point (or with ``cells=True`` one a
        cell, for a mesh made from arrays), for the same points and cells: the
        mesh is not built again, and the next render keeps its backend and
        plan (a time step of the same grid).  ``range`` as for the mesh
        (None: the values' own range).  ``field`` renames the scalar."""
        values = np.ascontiguousarray(values, dtype=np.float64).ravel()
        args = cli_arguments({"field": field, "range": _range(range, clim)})
        self._core.set_scalars(values, bool(cells), args)

    @property
    def field(self):
        """The scalar's name ("" when the mesh has none)."""
        return self._core.info()["field"]

    @property
    def info(self):
        """Counts, bounds and the scalar's range, as a dict."""
        return self._core.info()

    @property
    def last_stats(self):
        """stats.json of the last frame rendered (None before the first)."""
        import json
        text = self._core.last_stats()
        return None if text == "null" else json.loads(text)

    def __repr__(self):
        i = self._core.info()
        return (f"pray.Mesh({i['source']!r}: {i['vertices']} vertices, {i['tets']} tets, "
                f"field {i['field']!r})")


def _range(range, clim):
    if range is not None and clim is not None:
        raise TypeError("range= and clim= are the same option: give one")
    return range if range is not None else clim


def _from_grid(grid, args):
    return _pray.from_arrays(grid.label, grid.points, grid.connectivity, grid.offsets, grid.types,
                             grid.point_data, grid.cell_data, args)


def scene(spec, *, range=None, clim=None, quiet=False):
    """A built-in scene (``cube:N``, ``shell:N``, ``post:N``, ``demo``) as a Mesh."""
    self = Mesh.__new__(Mesh)
    self._core = _pray.load("--scene", spec,
                            _build_arguments(None, False, _range(range, clim), False, quiet))
    return self


def series(path, field=None, *, cell_to_point=False, range=None, clim=None, repair=False,
           quiet=False):
    """The meshes of a time series (a .pvd, or a pattern such as
    ``'run_%04d.vtu'``), one a file in time order, as ``(time, mesh)``.

    As ``pray render --mesh run.pvd`` does: the scalar's range is the whole
    series' (unless ``range`` is given), and the mesh is the same
    :class:`Mesh` each time, built again only when a file's points or cells
    differ from the last one's (else only its scalars are new)."""
    source = _pray.Series(os.fspath(path), _build_arguments(field, cell_to_point,
                                                            _range(range, clim), repair, quiet))
    mesh = Mesh.__new__(Mesh)
    core = None
    for i in builtins.range(len(source)):
        core = source.load(i, core)
        mesh._core = core
        yield source.file(i)[1], mesh
