"""What the Python package's tests share: the CLI to compare with, small
generated meshes, and the optional libraries that are installed here.

The tests import the package under test from PYTHONPATH (CTest points it at
the build folder's python/); PRAY_TEST_BINARY names the CLI (default: the
build folder's pray next to the package).
"""

import importlib.util
import os
import shutil
import subprocess
import tempfile
import unittest

import numpy as np

import pray

SOURCE_DIR = os.environ.get("PRAY_TEST_SOURCE_DIR",
                            os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
SAMPLES = os.path.join(SOURCE_DIR, "datasets", "samples")
# render()'s default transfer function as CLI arguments (none: the CLI's default).
DEFAULT_TF_ARGS = ["--tf", pray._options.default_tf()] if pray._options.default_tf() else []


def cli_binary():
    path = os.environ.get("PRAY_TEST_BINARY")
    if not path:
        package = os.path.dirname(os.path.abspath(pray.__file__))
        path = os.path.join(package, "..", "..", "pray")
    if not os.access(path, os.X_OK):
        raise unittest.SkipTest(f"no pray CLI at {path} (PRAY_TEST_BINARY)")
    return path


def installed(module):
    """Whether an optional library is importable here."""
    return importlib.util.find_spec(module) is not None


def run_cli(*args, check=True):
    """`pray ARGS...`: (exit code, stderr)."""
    p = subprocess.run([cli_binary(), *args], capture_output=True, text=True, timeout=300)
    if check and p.returncode != 0:
        raise AssertionError(f"pray {' '.join(args)}: exit {p.returncode}: {p.stderr}")
    return p.returncode, p.stderr


def cli_error_line(*args):
    """The one line `pray render ARGS` fails with (its "pray: error: " prefix off)."""
    code, err = run_cli("render", *args, check=False)
    assert code == 2, (code, err)
    lines = [l for l in err.splitlines() if "error" in l]
    assert len(lines) == 1, err
    return lines[0].split("error: ", 1)[1]


def bits(image):
    return np.ascontiguousarray(image, dtype=np.float32).view(np.uint32)


class TempDir(unittest.TestCase):
    """A test case with a temporary folder, removed after it."""

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="pray_py_")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def path(self, name):
        return os.path.join(self.dir, name)

    def cli_image(self, *args):
        """The EXR `pray render ARGS --out x.exr` writes, read back."""
        out = self.path(f"cli_{len(os.listdir(self.dir))}.exr")
        tf = [] if "--tf" in args else DEFAULT_TF_ARGS
        run_cli("render", *tf, *args, "--out", out, "--quiet")
        return pray.read_image(out)

    def assertBitwiseEqual(self, a, b, what=""):
        self.assertEqual(a.shape, b.shape, what)
        same = bits(a) == bits(b)
        if not same.all():
            self.fail(f"{what}: {int((~same).any(axis=-1).sum())} pixels differ, max "
                      f"{float(np.abs(a.astype(np.float64) - b).max()):g}")


def box_grid(nx=6, ny=5, nz=4, wedge_layers=2):
    """A box of nx x ny x nz unit cells, the lowest `wedge_layers` layers as
    two wedges a cell (split along the diagonal through each bottom quad's
    smallest point id, as the hexahedra above split theirs), the rest
    hexahedra; points at multiples of 0.1 (not exact in binary).  Point
    data: temperature (x + 2y + 3z), velocity (3 components); cell data:
    pressure (1 + the cell's index / count).  Returns (points, cells as
    (connectivity, offsets), types, point_data, cell_data)."""
    xs = np.arange(nx + 1) * 0.1
    ys = np.arange(ny + 1) * 0.1
    zs = np.arange(nz + 1) * 0.1
    z, y, x = np.meshgrid(zs, ys, xs, indexing="ij")
    points = np.column_stack([x.ravel(), y.ravel(), z.ravel()])

    def pid(i, j, k):
        return i + (nx + 1) * (j + (ny + 1) * k)

    connectivity, offsets, types = [], [0], []
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                h = [pid(i, j, k), pid(i + 1, j, k), pid(i + 1, j + 1, k), pid(i, j + 1, k),
                     pid(i, j, k + 1), pid(i + 1, j, k + 1), pid(i + 1, j + 1, k + 1),
                     pid(i, j + 1, k + 1)]
                if k < wedge_layers:
                    cells = [([h[0], h[1], h[2], h[4], h[5], h[6]], 13),
                             ([h[0], h[2], h[3], h[4], h[6], h[7]], 13)]
                else:
                    cells = [(h, 12)]
                for ids, t in cells:
                    connectivity += ids
                    offsets.append(offsets[-1] + len(ids))
                    types.append(t)
    ncells = len(types)
    point_data = {
        "temperature": points[:, 0] + 2 * points[:, 1] + 3 * points[:, 2],
        "velocity": np.column_stack([points[:, 1], -points[:, 0], 0.5 * points[:, 2]]),
    }
    cell_data = {"pressure": 1.0 + np.arange(ncells) / ncells}
    return (points, (np.array(connectivity), np.array(offsets)), np.array(types), point_data,
            cell_data)


def write_vtu(path, points, cells, types, point_data, cell_data):
    """An ascii .vtu of the arrays (as VTK writes them: Float64, Int64, UInt8)."""
    connectivity, offsets = cells

    def array(name, values, kind, components=1):
        flat = " ".join(repr(float(v)) if kind == "Float64" else str(int(v))
                        for v in np.asarray(values).ravel())
        attr = f' Name="{name}"' if name else ""
        return (f'<DataArray type="{kind}"{attr} NumberOfComponents="{components}" '
                f'format="ascii">{flat}</DataArray>\n')

    def data(arrays):
        return "".join(array(n, v, "Float64", 1 if np.ndim(v) == 1 else np.shape(v)[1])
                       for n, v in arrays.items())

    text = (
        '<?xml version="1.0"?>\n'
        '<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian">\n'
        "<UnstructuredGrid>\n"
        f'<Piece NumberOfPoints="{len(points)}" NumberOfCells="{len(types)}">\n'
        f"<PointData>\n{data(point_data)}</PointData>\n"
        f"<CellData>\n{data(cell_data)}</CellData>\n"
        f"<Points>\n{array('', points, 'Float64', 3)}</Points>\n"
        "<Cells>\n"
        f"{array('connectivity', connectivity, 'Int64')}"
        f"{array('offsets', offsets[1:], 'Int64')}"
        f"{array('types', types, 'UInt8')}"
        "</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n")
    with open(path, "w") as f:
        f.write(text)
    return path


def read_vtk(path):
    """A file read by VTK's own reader (a vtkUnstructuredGrid)."""
    if path.endswith(".vtk"):
        from vtkmodules.vtkIOLegacy import vtkUnstructuredGridReader as Reader
    else:
        from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader as Reader
    reader = Reader()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()
