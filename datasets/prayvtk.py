"""Legacy VTK writer/reader for tetrahedral meshes, shared by datasets/generate.py and
tools/convert.py (numpy only, no VTK needed).

write_vtk() writes what pray reads and what VTK/ParaView read: `# vtk DataFile Version 4.2`,
BINARY (big-endian), UNSTRUCTURED_GRID, float32 POINTS, CELLS with counts (type 10 = VTK_TETRA
only), and the scalar as POINT_DATA `SCALARS name float 1`.  Tetrahedra are reoriented to
positive volume before writing, so `pray info` reports reoriented_tets = 0.
"""
import os

import numpy as np


def orient_positive(points, tets):
    """Returns tets with vertices 2 and 3 swapped where the signed volume is negative."""
    p = points.astype(np.float64)
    a, b, c, d = (p[tets[:, k]] for k in range(4))
    vol6 = np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a)
    tets = tets.copy()
    neg = vol6 < 0
    tets[neg, 2], tets[neg, 3] = tets[neg, 3].copy(), tets[neg, 2].copy()
    return tets, np.abs(vol6) / 6.0


def compact(points, tets, *arrays):
    """Drops unreferenced points; returns (points, tets, arrays...) renumbered."""
    used = np.zeros(len(points), dtype=bool)
    used[tets.ravel()] = True
    remap = np.full(len(points), -1, dtype=np.int64)
    remap[used] = np.arange(int(used.sum()))
    out = [points[used], remap[tets]]
    out += [a[used] for a in arrays]
    return tuple(out)


def write_vtk(path, points, tets, scalar, name="scalar", title="pray dataset", ascii=False,
              hexes=None):
    """Writes a legacy VTK 4.2 unstructured grid of tetrahedra (and, if given, hexahedra in
    VTK_HEXAHEDRON order, cell type 12, which pray splits itself) with one point scalar."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    tets = np.ascontiguousarray(tets, dtype=np.int64)
    scalar = np.ascontiguousarray(scalar, dtype=np.float64).reshape(-1)
    if len(scalar) != len(points):
        raise ValueError("scalar has %d values for %d points" % (len(scalar), len(points)))
    if not (np.isfinite(points).all() and np.isfinite(scalar).all()):
        raise ValueError("points or scalar contain NaN/Inf")
    tets, _ = orient_positive(points.astype(np.float32), tets)
    hexes = (np.zeros((0, 8), dtype=np.int64) if hexes is None
             else np.ascontiguousarray(hexes, dtype=np.int64).reshape(-1, 8))
    n, m, mh = len(points), len(tets), len(hexes)
    name = "".join(ch if ch.isalnum() or ch in "_-." else "_" for ch in name) or "scalar"
    tmp = path + ".part"
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(tmp, "wb") as f:
        kind = "ASCII" if ascii else "BINARY"
        f.write(("# vtk DataFile Version 4.2\n%s\n%s\nDATASET UNSTRUCTURED_GRID\n"
                 % (title[:200], kind)).encode())
        f.write(("POINTS %d float\n" % n).encode())
        if ascii:
            np.savetxt(f, points.astype(np.float32), fmt="%.9g")
        else:
            f.write(points.astype(">f4").tobytes())
            f.write(b"\n")
        f.write(("CELLS %d %d\n" % (m + mh, 5 * m + 9 * mh)).encode())
        cells = np.empty((m, 5), dtype=np.int64)
        cells[:, 0] = 4
        cells[:, 1:] = tets
        hcells = np.empty((mh, 9), dtype=np.int64)
        hcells[:, 0] = 8
        hcells[:, 1:] = hexes
        types = np.concatenate([np.full(m, 10), np.full(mh, 12)])
        if ascii:
            np.savetxt(f, cells, fmt="%d")
            np.savetxt(f, hcells, fmt="%d")
        else:
            f.write(cells.astype(">i4").tobytes())
            f.write(hcells.astype(">i4").tobytes())
            f.write(b"\n")
        f.write(("CELL_TYPES %d\n" % (m + mh)).encode())
        if ascii:
            np.savetxt(f, types, fmt="%d")
        else:
            f.write(types.astype(">i4").tobytes())
            f.write(b"\n")
        f.write(("POINT_DATA %d\nSCALARS %s float 1\nLOOKUP_TABLE default\n" % (n, name)).encode())
        if ascii:
            np.savetxt(f, scalar.astype(np.float32), fmt="%.9g")
        else:
            f.write(scalar.astype(">f4").tobytes())
            f.write(b"\n")
    os.replace(tmp, path)
    return m + mh


def read_vtk(path):
    """Reads back a file written by write_vtk (BINARY 4.2, tets only): points, tets, scalar.

    Only for our own files; general inputs go through meshio in tools/convert.py."""
    with open(path, "rb") as f:
        data = f.read()

    pos = 0

    def line():
        nonlocal pos
        end = data.index(b"\n", pos)
        text = data[pos:end].decode("ascii", "replace").strip()
        pos = end + 1
        return text

    for _ in range(4):
        hdr = line()
    if "BINARY" not in data[:200].decode("ascii", "replace"):
        raise ValueError(path + ": read_vtk handles BINARY files only")
    n = int(line().split()[1])
    pts = np.frombuffer(data, ">f4", 3 * n, pos).reshape(n, 3).astype(np.float64)
    pos += 12 * n + 1
    m = int(line().split()[1])
    cells = np.frombuffer(data, ">i4", 5 * m, pos).reshape(m, 5)
    pos += 20 * m + 1
    line()
    pos += 4 * m + 1
    line()
    line()
    line()
    s = np.frombuffer(data, ">f4", n, pos).astype(np.float64)
    del hdr
    return pts, cells[:, 1:].astype(np.int64), s
