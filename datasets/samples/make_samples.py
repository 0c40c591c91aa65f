#!/usr/bin/env python3
"""Regenerates the tiny regression fixtures in this folder with real tools.

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install vtk meshio numpy
    /tmp/venv/bin/python datasets/samples/make_samples.py

The files are read by tests/unit/loaders_test.cpp (VtkSamples*, TetGenSamples*).  The mesh
is a unit cube split into 6 tetrahedra around its main diagonal (plus, in some files, a
triangle that the loader must skip), and two hexahedra sharing a face.  Point scalar
"temperature" = x + 2y + 3z; "pressure" = 10 - x; "velocity" is a 3-component array.
"""
import os

import meshio
import numpy as np
import vtk
from vtk.util.numpy_support import numpy_to_vtk

HERE = os.path.dirname(os.path.abspath(__file__))

CUBE_POINTS = np.array(
    [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]],
    dtype=np.float64)
# Kuhn split of the cube along the diagonal 0-6: six tetrahedra sharing faces.
CUBE_TETS = [[0, 1, 2, 6], [0, 2, 3, 6], [0, 3, 7, 6], [0, 7, 4, 6], [0, 4, 5, 6], [0, 5, 1, 6]]

HEX_POINTS = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1, 2)],
                      dtype=np.float64)
# VTK_HEXAHEDRON order: bottom quad then top quad; the two cells share the face x = 1.
HEX_CELLS = [[0, 1, 4, 3, 6, 7, 10, 9], [1, 2, 5, 4, 7, 8, 11, 10]]


def point_arrays(points):
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    return {
        "temperature": x + 2 * y + 3 * z,
        "pressure": 10 - x,
        "velocity": np.stack([y, -x, z], axis=1),
    }


def vtk_grid(points, cells, with_triangle=False):
    """A vtkUnstructuredGrid with point, cell and dataset-level field data."""
    grid = vtk.vtkUnstructuredGrid()
    vpoints = vtk.vtkPoints()
    vpoints.SetData(numpy_to_vtk(points.astype(np.float32), deep=True))
    grid.SetPoints(vpoints)
    for cell in cells:
        kind = vtk.VTK_TETRA if len(cell) == 4 else vtk.VTK_HEXAHEDRON
        grid.InsertNextCell(kind, len(cell), cell)
    if with_triangle:
        grid.InsertNextCell(vtk.VTK_TRIANGLE, 3, [0, 1, 2])
    for name, values in point_arrays(points).items():
        array = numpy_to_vtk(np.ascontiguousarray(values, dtype=np.float32), deep=True)
        array.SetName(name)
        if values.ndim == 2:  # gives the writer a METADATA block to emit
            for k, label in enumerate("uvw"):
                array.SetComponentName(k, label)
        grid.GetPointData().AddArray(array)
    grid.GetPointData().SetActiveScalars("temperature")
    material = numpy_to_vtk(np.arange(grid.GetNumberOfCells(), dtype=np.int32), deep=True)
    material.SetName("material")
    grid.GetCellData().AddArray(material)
    time = numpy_to_vtk(np.array([0.5]), deep=True)
    time.SetName("TIME")
    grid.GetFieldData().AddArray(time)
    return grid


def write_vtk(name, grid, binary, version=None):
    writer = vtk.vtkUnstructuredGridWriter()
    writer.SetFileName(os.path.join(HERE, name))
    writer.SetInputData(grid)
    if binary:
        writer.SetFileTypeToBinary()
    else:
        writer.SetFileTypeToASCII()
    if version is not None:
        writer.SetFileVersion(version)
    writer.Write()


def write_meshio(name, points, cells, file_format, binary=None, arrays=None):
    arrays = point_arrays(points) if arrays is None else arrays
    mesh = meshio.Mesh(points, cells, point_data=arrays)
    kwargs = {} if binary is None else {"binary": binary}
    meshio.write(os.path.join(HERE, name), mesh, file_format=file_format, **kwargs)


# A 3 x 1 x 1 box of mixed cells on the lattice id = i + 4 j + 8 k: the first cube as two
# wedges, the second as three pyramids with their apex at its corner 14, the third a hexahedron.
MIXED_POINTS = np.array([[i, j, k] for k in (0, 1) for j in (0, 1) for i in (0, 1, 2, 3)],
                        dtype=np.float64)
MIXED_CELLS = [
    (vtk.VTK_WEDGE, [0, 1, 5, 8, 9, 13]),
    (vtk.VTK_WEDGE, [0, 5, 4, 8, 13, 12]),
    (vtk.VTK_PYRAMID, [1, 5, 13, 9, 14]),
    (vtk.VTK_PYRAMID, [1, 2, 10, 9, 14]),
    (vtk.VTK_PYRAMID, [1, 2, 6, 5, 14]),
    (vtk.VTK_HEXAHEDRON, [2, 3, 7, 6, 10, 11, 15, 14]),
]


def mixed_grid():
    """The mixed box with point data temperature, cell data material and pressure."""
    grid = vtk.vtkUnstructuredGrid()
    vpoints = vtk.vtkPoints()
    vpoints.SetData(numpy_to_vtk(MIXED_POINTS.astype(np.float32), deep=True))
    grid.SetPoints(vpoints)
    for kind, cell in MIXED_CELLS:
        grid.InsertNextCell(kind, len(cell), cell)
    temperature = numpy_to_vtk(point_arrays(MIXED_POINTS)["temperature"].astype(np.float32),
                               deep=True)
    temperature.SetName("temperature")
    grid.GetPointData().AddArray(temperature)
    material = numpy_to_vtk(np.arange(len(MIXED_CELLS), dtype=np.int32), deep=True)
    material.SetName("material")
    grid.GetCellData().AddArray(material)
    pressure = numpy_to_vtk(np.linspace(1.0, 2.0, len(MIXED_CELLS)), deep=True)
    pressure.SetName("pressure")
    grid.GetCellData().AddArray(pressure)
    return grid


def double_points(grid):
    """A copy of grid with Float64 points."""
    out = vtk.vtkUnstructuredGrid()
    out.DeepCopy(grid)
    points = vtk.vtkPoints()
    points.SetDataTypeToDouble()
    points.DeepCopy(grid.GetPoints())
    double = vtk.vtkPoints()
    double.SetDataTypeToDouble()
    for i in range(points.GetNumberOfPoints()):
        double.InsertNextPoint(points.GetPoint(i))
    out.SetPoints(double)
    return out


def write_vtu(name, grid, mode, compressed, header64=True, ids32=False, big_endian=False,
              raw=True):
    """vtkXMLUnstructuredGridWriter in one of its layouts: mode ascii, binary or appended."""
    writer = vtk.vtkXMLUnstructuredGridWriter()
    writer.SetFileName(os.path.join(HERE, name))
    writer.SetInputData(grid)
    {"ascii": writer.SetDataModeToAscii, "binary": writer.SetDataModeToBinary,
     "appended": writer.SetDataModeToAppended}[mode]()
    if mode == "appended":
        writer.SetEncodeAppendedData(not raw)
    if compressed:
        writer.SetCompressorTypeToZLib()
    else:
        writer.SetCompressorTypeToNone()
    if header64:
        writer.SetHeaderTypeToUInt64()
    else:
        writer.SetHeaderTypeToUInt32()
    if ids32:
        writer.SetIdTypeToInt32()
    if big_endian:
        writer.SetByteOrderToBigEndian()
    assert writer.Write() == 1, name


def write_pvtu(name, grid):
    """Two pieces by vtkXMLPUnstructuredGridWriter over vtkExtractUnstructuredGridPiece."""
    import vtkmodules.vtkFiltersParallel  # noqa: F401 (registers the piece filter)
    piece = vtk.vtkExtractUnstructuredGridPiece()
    piece.SetInputData(grid)
    writer = vtk.vtkXMLPUnstructuredGridWriter()
    writer.SetFileName(os.path.join(HERE, name))
    writer.SetInputConnection(piece.GetOutputPort())
    writer.SetNumberOfPieces(2)
    writer.SetStartPiece(0)
    writer.SetEndPiece(1)
    writer.SetDataModeToAppended()
    writer.SetCompressorTypeToZLib()
    assert writer.Write() == 1, name


def main():
    cube = vtk_grid(CUBE_POINTS, CUBE_TETS, with_triangle=True)
    # Every layout of vtkXMLUnstructuredGridWriter, on the cube of the .vtk files.
    write_vtu("vtk9_ascii.vtu", cube, "ascii", False)
    write_vtu("vtk9_binary.vtu", cube, "binary", False, header64=False)
    write_vtu("vtk9_binary_zlib.vtu", cube, "binary", True)
    write_vtu("vtk9_binary_zlib_u32.vtu", double_points(cube), "binary", True, header64=False,
              ids32=True)
    write_vtu("vtk9_appended_raw.vtu", cube, "appended", False)
    write_vtu("vtk9_appended_raw_zlib.vtu", cube, "appended", True)
    write_vtu("vtk9_appended_raw_zlib_u32.vtu", double_points(cube), "appended", True,
              header64=False, ids32=True)
    write_vtu("vtk9_appended_base64.vtu", cube, "appended", False, header64=False, raw=False)
    write_vtu("vtk9_appended_base64_zlib.vtu", cube, "appended", True, raw=False)
    write_vtu("vtk9_big_endian.vtu", cube, "appended", False, big_endian=True)
    mixed = mixed_grid()
    write_vtu("vtk9_mixed.vtu", mixed, "appended", True)
    write_vtk("vtk9_mixed.vtk", mixed, binary=True)
    write_pvtu("vtk9_pieces.pvtu", mixed)
    write_vtk("vtk9_ascii_51.vtk", cube, binary=False)
    write_vtk("vtk9_binary_51.vtk", cube, binary=True)
    write_vtk("vtk9_ascii_42.vtk", cube, binary=False, version=42)
    write_vtk("vtk9_binary_42.vtk", cube, binary=True, version=42)
    write_vtk("vtk9_hexes.vtk", vtk_grid(HEX_POINTS, HEX_CELLS), binary=True)
    # meshio 5.3 maps file_format="vtk51" to its 4.2 writer; "vtk" is the real 5.1 writer.
    write_meshio("meshio_binary_51.vtk", CUBE_POINTS, [("tetra", CUBE_TETS)], "vtk", True)
    write_meshio("meshio_ascii_42.vtk", CUBE_POINTS, [("tetra", CUBE_TETS)], "vtk42", False)
    # meshio's TetGen writer takes the ":ref" array as the boundary marker and the others as
    # node attributes; scalar arrays only.
    tetgen_arrays = {
        "marker:ref": np.arange(8),
        "temperature": point_arrays(CUBE_POINTS)["temperature"],
    }
    write_meshio("meshio_tetgen.node", CUBE_POINTS, [("tetra", CUBE_TETS)], "tetgen",
                 arrays=tetgen_arrays)


if __name__ == "__main__":
    main()
