#!/usr/bin/env python3
"""Converts a volume mesh that meshio reads (.vtu, .msh, Exodus .e/.exo, TetGen .node/.ele,
Medit .mesh, XDMF, legacy .vtk, ...) into the legacy .vtk that pray reads.

    /usr/bin/python3 tools/convert.py IN [-o OUT.vtk] [--field NAME] [--list-fields]
                                     [--format MESHIO_FORMAT] [--ascii]

Output: `# vtk DataFile Version 4.2`, BINARY (or --ascii), UNSTRUCTURED_GRID with tetrahedra
(type 10) and hexahedra (type 12, which pray splits consistently itself), one POINT_DATA scalar.
  * tetra10 and other higher-order tetrahedra/hexahedra keep their corner nodes;
  * wedges (3 tets) and pyramids (2 tets) are split by the smallest-global-index rule, so the
    split is conforming between neighbours;
  * surface, line and vertex cells are dropped (counted on stderr);
  * the scalar: --field NAME (point data; NAME:K takes component K, NAME:mag the magnitude;
    a cell-data array is averaged onto the points), else the first one-component point array
    that is not a marker (gmsh:*, *:ref*), else zeros with a warning.
--list-fields prints one line per array: `point|cell NAME components min max`.
Bad input (missing file, unknown format, no volume cells, unknown field, NaN/Inf) exits 2 with
one line `convert: FILE: problem`.  Needs meshio (Debian python3-meshio; Exodus also needs
python3-netcdf4, XDMF/H5M python3-h5py).
"""
import argparse
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "datasets"))


class BadInput(Exception):
    pass


TET_TYPES = {"tetra": 4, "tetra10": 4, "tetra14": 4}  # corners first in every meshio order
HEX_TYPES = {"hexahedron": 8, "hexahedron20": 8, "hexahedron24": 8, "hexahedron27": 8}
WEDGE_TYPES = {"wedge": 6, "wedge12": 6, "wedge15": 6, "wedge18": 6}
PYRAMID_TYPES = {"pyramid": 5, "pyramid13": 5, "pyramid14": 5}


def split_pyramids(c):
    """VTK pyramid (base 0-3, apex 4) -> 2 tets, base diagonal through its smallest vertex."""
    base = c[:, :4]
    p = np.argmin(base, axis=1) % 2  # 0: diagonal 0-2, 1: diagonal 1-3
    a = np.where(p[:, None] == 0, c[:, [0, 1, 2, 4]], c[:, [1, 2, 3, 4]])
    b = np.where(p[:, None] == 0, c[:, [0, 2, 3, 4]], c[:, [1, 3, 0, 4]])
    return np.concatenate([a, b])


def split_wedges(c):
    """VTK wedge (triangles 0-1-2 and 3-4-5) -> 3 tets by the smallest-index rule."""
    perms = []
    for p in range(6):
        q = p % 3
        lo = [q, (q + 1) % 3, (q + 2) % 3]
        hi = [i + 3 for i in lo]
        perms.append(lo + hi if p < 3 else hi + lo)
    perms = np.array(perms)
    w = np.take_along_axis(c, perms[np.argmin(c, axis=1)], axis=1)  # smallest vertex at 0
    t1 = w[:, [0, 4, 5, 3]]
    diag15 = np.minimum(w[:, 1], w[:, 5]) < np.minimum(w[:, 2], w[:, 4])
    t2 = np.where(diag15[:, None], w[:, [0, 1, 2, 5]], w[:, [0, 1, 2, 4]])
    t3 = np.where(diag15[:, None], w[:, [0, 1, 5, 4]], w[:, [0, 2, 5, 4]])
    return np.concatenate([t1, t2, t3])


def read_mesh(path, fmt):
    import meshio

    if not os.path.exists(path):
        raise BadInput("no such file")
    import contextlib
    import io
    import logging

    # meshio prints its own diagnostics and may call sys.exit(1): keep them, report one line.
    chatter = io.StringIO()
    logging.disable(logging.CRITICAL)
    try:
        with contextlib.redirect_stdout(chatter), contextlib.redirect_stderr(chatter):
            return meshio.read(path, file_format=fmt)
    except (Exception, SystemExit) as e:  # meshio raises many kinds
        text = (str(e) if not isinstance(e, SystemExit) else "") or chatter.getvalue()
        lines = [ln.strip() for ln in text.strip().splitlines() if ln.strip()]
        detail = lines[-1] if lines else type(e).__name__
        raise BadInput("cannot read%s (%s)" % (" as " + fmt if fmt else "", detail[:200]))
    finally:
        logging.disable(logging.NOTSET)


def arrays(mesh):
    """(kind, name, values (n, k)) for every point and cell array."""
    out = []
    for name, v in mesh.point_data.items():
        v = np.asarray(v)
        out.append(("point", name, v.reshape(len(v), -1)))
    for name, blocks in mesh.cell_data.items():
        try:
            v = np.concatenate([np.asarray(b).reshape(len(b), -1) for b in blocks])
        except ValueError:
            continue
        out.append(("cell", name, v))
    return out


def is_marker(name):
    n = name.lower()
    return n.startswith("gmsh:") or ":ref" in n or n in ("medit:ref", "cell_tags", "point_tags")


def volume_cells(mesh):
    tets, hexes, dropped, cell_index = [], [], {}, []
    for bi, block in enumerate(mesh.cells):
        t, d = block.type, np.asarray(block.data, dtype=np.int64)
        if t in TET_TYPES:
            tets.append(d[:, :4])
            cell_index.append((bi, 4))
        elif t in HEX_TYPES:
            hexes.append(d[:, :8])
            cell_index.append((bi, 8))
        elif t in WEDGE_TYPES:
            tets.append(split_wedges(d[:, :6]))
            cell_index.append((bi, 6))
        elif t in PYRAMID_TYPES:
            tets.append(split_pyramids(d[:, :5]))
            cell_index.append((bi, 5))
        else:
            dropped[t] = dropped.get(t, 0) + len(d)
    tets = np.concatenate(tets) if tets else np.zeros((0, 4), dtype=np.int64)
    hexes = np.concatenate(hexes) if hexes else np.zeros((0, 8), dtype=np.int64)
    return tets, hexes, dropped, cell_index


def choose_scalar(mesh, field, tets, hexes, cell_index, warn):
    n = len(mesh.points)
    available = arrays(mesh)
    if field is None:
        for kind, name, v in available:
            if kind == "point" and v.shape[1] == 1 and not is_marker(name):
                return name, v[:, 0].astype(np.float64)
        warn("no one-component point array; writing a zero scalar (use --field)")
        return "zero", np.zeros(n)
    name, _, comp = field.partition(":")
    if name not in {a[1] for a in available}:
        if field in {a[1] for a in available}:  # names like "tetgen:attr1" contain ':'
            name, comp = field, ""
        else:
            names = ", ".join(sorted({a[1] for a in available})) or "none"
            raise BadInput("no field '%s' (fields: %s)" % (field, names))
    kind, _, v = next(a for a in available if a[1] == name)
    if v.shape[1] > 1:
        if comp in ("", "mag"):
            if comp == "":
                warn("field '%s' has %d components: using the magnitude (NAME:K picks one)"
                     % (name, v.shape[1]))
            values = np.linalg.norm(v.astype(np.float64), axis=1)
        else:
            try:
                k = int(comp)
                assert 0 <= k < v.shape[1]
            except (ValueError, AssertionError):
                raise BadInput("field '%s': component '%s' not in 0..%d or 'mag'"
                               % (name, comp, v.shape[1] - 1))
            values = v[:, k].astype(np.float64)
    else:
        values = v[:, 0].astype(np.float64)
    if kind == "cell":
        # Average the cell values onto the points of the volume cells they belong to.
        blocks = mesh.cell_data[name]
        acc, cnt = np.zeros(n), np.zeros(n)
        offsets = np.cumsum([0] + [len(b) for b in blocks])
        for bi, corners in cell_index:
            vals = values[offsets[bi]:offsets[bi] + len(blocks[bi])]
            conn = np.asarray(mesh.cells[bi].data, dtype=np.int64)[:, :corners]
            np.add.at(acc, conn.ravel(), np.repeat(vals, conn.shape[1]))
            np.add.at(cnt, conn.ravel(), 1)
        warn("'%s' is cell data: averaged onto the points" % name)
        values = np.where(cnt > 0, acc / np.maximum(cnt, 1), 0.0)
    return name.replace(":", "_") + ("_" + comp if comp else ""), values


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0] + "..",
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n", 1)[1])
    ap.add_argument("input")
    ap.add_argument("-o", "--output", help="output .vtk (default: IN with .vtk, or IN.pray.vtk)")
    ap.add_argument("--field", help="scalar: point or cell array name, NAME:K or NAME:mag")
    ap.add_argument("--list-fields", action="store_true", help="list the arrays and exit")
    ap.add_argument("--format", help="meshio file format, when the extension does not say")
    ap.add_argument("--ascii", action="store_true", help="write ASCII instead of BINARY")
    a = ap.parse_args(argv)

    def warn(msg):
        print("convert: %s: warning: %s" % (a.input, msg), file=sys.stderr)

    try:
        mesh = read_mesh(a.input, a.format)
        if a.list_fields:
            for kind, name, v in arrays(mesh):
                fin = v[np.isfinite(v)] if v.size else v
                lo = float(fin.min()) if fin.size else float("nan")
                hi = float(fin.max()) if fin.size else float("nan")
                print("%s %s %d %.9g %.9g" % (kind, name, v.shape[1], lo, hi))
            return 0
        points = np.asarray(mesh.points, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] < 3:
            if points.ndim == 2 and points.shape[1] == 2:
                raise BadInput("2-D points: pray needs a volume mesh")
            raise BadInput("points are not 3-D")
        points = points[:, :3]
        tets, hexes, dropped, cell_index = volume_cells(mesh)
        if dropped:
            warn("dropped non-volume cells: " +
                 ", ".join("%d %s" % (c, t) for t, c in sorted(dropped.items())))
        if len(tets) + len(hexes) == 0:
            raise BadInput("no volume cells (tetrahedra, hexahedra, wedges, pyramids)")
        for arr in (tets, hexes):
            if arr.size and (arr.min() < 0 or arr.max() >= len(points)):
                raise BadInput("cell refers to point %d of %d" % (int(arr.max()), len(points)))
        if not np.isfinite(points).all():
            raise BadInput("a point coordinate is NaN/Inf")
        name, scalar = choose_scalar(mesh, a.field, tets, hexes, cell_index, warn)
        if not np.isfinite(scalar).all():
            raise BadInput("field '%s' has NaN/Inf values" % name)
        # Keep only points used by volume cells (surface-only points would be stray vertices).
        from prayvtk import write_vtk

        used = np.zeros(len(points), dtype=bool)
        used[tets.ravel()] = True
        used[hexes.ravel()] = True
        remap = np.full(len(points), -1, dtype=np.int64)
        remap[used] = np.arange(int(used.sum()))
        out = a.output
        if not out:
            stem = os.path.splitext(a.input)[0]
            out = stem + (".pray.vtk" if a.input.endswith(".vtk") else ".vtk")
        title = "converted from %s by tools/convert.py" % os.path.basename(a.input)
        write_vtk(out, points[used], remap[tets], scalar[used], name, title, a.ascii,
                  hexes=remap[hexes])
        print("convert: wrote %s: %d points, %d tets, %d hexahedra, scalar '%s' [%.6g, %.6g]"
              % (out, int(used.sum()), len(tets), len(hexes), name,
                 float(scalar[used].min()), float(scalar[used].max())), file=sys.stderr)
        return 0
    except BadInput as e:
        print("convert: %s: %s" % (a.input, e), file=sys.stderr)
        return 2
    except (OSError, ValueError) as e:
        print("convert: %s: %s" % (a.input, str(e).strip().splitlines()[-1] if str(e) else
                                   type(e).__name__), file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
