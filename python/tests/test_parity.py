"""The image from Python is bitwise the CLI's EXR for the same mesh, options
and camera, for every kind of mesh input installed here (a path and NumPy
arrays always; meshio, pyvista and VTK when importable)."""

import os
import unittest

import numpy as np

import pray
import support
from support import box_grid, installed, read_vtk, write_vtu

# (CLI arguments, the same as render() keywords): defaults, then options
# that take other paths through the renderer.
CASES = [
    ([], {}),  # render()'s defaults
    (["--field", "temperature", "--tf", "fire", "--density", "3", "--width", "40", "--height",
      "30", "--rotate", "20,35,0"],
     dict(field="temperature", cmap="fire", density=3, size=(40, 30), rotate=(20, 35, 0))),
    (["--field", "pressure", "--tiles", "regular:4", "--devices", "2", "--precision", "double",
      "--size", "36"],
     dict(scalars="pressure", tiles="regular:4", devices=2, precision="double", size=36)),
    (["--field", "temperature", "--range", "0.2,1.1", "--integrator", "linear:3", "--cull", "off",
      "--size", "32", "--backend", "cpu"],
     dict(field="temperature", clim=(0.2, 1.1), integrator="linear:3", cull=False, size=32,
          backend="cpu")),
    (["--field", "velocity:y", "--tf", "viridis", "--opacity-unit-distance", "0.5", "--legend",
      "--size", "64x40"],
     dict(field="velocity:y", cmap="viridis", opacity_unit_distance=0.5, legend=True,
          size=(64, 40))),
    (["--field", "velocity", "--tf", "Black-Body Radiation", "--size", "30"],
     dict(field="velocity", tf="Black-Body Radiation", size=30)),
]
CAMERA = {"position": (1.3, -0.4, 2.2), "focal_point": (0.3, 0.25, 0.2), "view_up": (0, 0, 1),
          "view_angle": 35.0}
CAMERA_ARGS = ["--camera-position", "1.3,-0.4,2.2", "--camera-focal-point", "0.3,0.25,0.2",
               "--camera-view-up", "0,0,1", "--camera-view-angle", "35"]


def mesh_kinds(path, arrays=None):
    """name -> a function making the mesh input of that kind for `path`."""
    kinds = {"path": lambda: path}
    if arrays is not None:
        kinds["arrays"] = lambda: ("arrays", arrays)
    if installed("meshio"):
        import meshio
        kinds["meshio"] = lambda: meshio.read(path)
    if installed("pyvista"):
        import pyvista
        kinds["pyvista"] = lambda: pyvista.read(path)
    if installed("vtkmodules"):
        kinds["vtk"] = lambda: read_vtk(path)
    return kinds


def as_mesh(kind, source, **build):
    if isinstance(source, tuple) and source[0] == "arrays":
        points, cells, types, point_data, cell_data = source[1]
        return pray.Mesh.from_arrays(points, cells, types, point_data, cell_data, **build)
    return pray.Mesh(source, **build)


class Parity(support.TempDir):
    def setUp(self):
        super().setUp()
        self.arrays = box_grid()
        self.grid = write_vtu(self.path("grid.vtu"), *self.arrays)

    def check_cases(self, path, arrays=None, cases=CASES):
        for kind, make in mesh_kinds(path, arrays).items():
            for cli_args, kwargs in cases:
                with self.subTest(kind=kind, args=" ".join(cli_args)):
                    expected = self.cli_image("--mesh", path, *cli_args)
                    kwargs = dict(kwargs)
                    build = {k: kwargs.pop(k) for k in ("field", "scalars", "clim")
                             if k in kwargs}
                    names = {"clim": "range", "scalars": "field"}
                    mesh = as_mesh(kind, make(), **{names.get(k, k): v for k, v in build.items()})
                    image = pray.render(mesh, **kwargs)
                    self.assertEqual(image.dtype, np.float32)
                    self.assertBitwiseEqual(image, expected, f"{kind} {cli_args}")
                    # a mesh built for the call renders the same
                    again = pray.render(make() if kind != "arrays" else mesh, **build, **kwargs)
                    self.assertBitwiseEqual(again, expected, f"{kind} {cli_args}, built per call")

    def test_generated_grid_every_kind(self):
        self.check_cases(self.grid, self.arrays)

    def test_vtk_written_mixed_cells(self):
        # wedges, pyramids and a hexahedron written by VTK 9 (meshio stores
        # wedges in another vertex order: the conversion must undo it)
        self.check_cases(os.path.join(support.SAMPLES, "vtk9_mixed.vtu"),
                         cases=[([], {}), (["--field", "pressure"], dict(field="pressure"))])

    def test_legacy_vtk_file(self):
        self.check_cases(os.path.join(support.SAMPLES, "vtk9_mixed.vtk"), cases=[([], {})])

    def test_camera_dict(self):
        expected = self.cli_image("--mesh", self.grid, *CAMERA_ARGS, "--size", "40")
        for kind, make in mesh_kinds(self.grid, self.arrays).items():
            with self.subTest(kind=kind):
                image = pray.render(as_mesh(kind, make()), camera=CAMERA, size=40)
                self.assertBitwiseEqual(image, expected, kind)

    def test_parallel_camera_and_orbit_frames(self):
        # frame F of an orbit, stride degrees apart, as the CLI's frame F
        args = ["--camera-position", "2,1.5,3", "--camera-parallel-scale", "0.6", "--size", "32",
                "--stride", "25", "--frames", "3"]
        pattern = self.path("orbit_%04d.exr")
        support.run_cli("render", *support.DEFAULT_TF_ARGS, "--mesh", self.grid, *args, "--out",
                        pattern, "--quiet")
        mesh = pray.Mesh(self.grid)
        camera = {"position": (2, 1.5, 3), "parallel_scale": 0.6, "parallel_projection": True,
                  "view_angle": 30}
        for f in range(3):
            image = pray.render(mesh, camera=camera, size=32, stride=25, frame=f)
            self.assertBitwiseEqual(image, pray.read_image(pattern % f), f"frame {f}")

    def test_fitted_view_frames_reuse_the_mesh(self):
        pattern = self.path("turn_%04d.exr")
        support.run_cli("render", *support.DEFAULT_TF_ARGS, "--mesh", self.grid, "--size", "32",
                        "--frames", "4", "--stride", "30", "--devices", "2", "--out", pattern,
                        "--quiet")
        mesh = pray.Mesh(self.grid)
        for f in range(4):
            image = pray.render(mesh, size=32, devices=2, rotate=(0, 30 * f, 0))
            self.assertBitwiseEqual(image, pray.read_image(pattern % f), f"frame {f}")
        self.assertEqual(mesh.info["setups"], 1)  # one backend and plan for all four

    def test_pvcc_camera_file(self):
        for name in ("paraview511_perspective.pvcc", "paraview511_parallel.pvcc"):
            pvcc = os.path.join(support.SAMPLES, name)
            expected = self.cli_image("--mesh", self.grid, "--camera", pvcc, "--size", "32")
            with self.subTest(camera=name):
                image = pray.render(pray.Mesh(self.grid), camera=pvcc, size=32)
                self.assertBitwiseEqual(image, expected, name)

    @unittest.skipUnless(installed("pyvista"), "pyvista is not installed")
    def test_pyvista_camera(self):
        import pyvista
        camera = pyvista.Camera()
        camera.position = (1.1, 0.9, 2.5)
        camera.focal_point = (0.3, 0.2, 0.1)
        camera.up = (0.0, 1.0, 0.0)
        camera.view_angle = 25.0
        args = ["--camera-position", "1.1,0.9,2.5", "--camera-focal-point", "0.3,0.2,0.1",
                "--camera-view-up", "0,1,0", "--camera-view-angle", "25", "--size", "40"]
        expected = self.cli_image("--mesh", self.grid, *args)
        mesh = pray.Mesh(pyvista.read(self.grid))
        self.assertBitwiseEqual(pray.render(mesh, camera=camera, size=40), expected, "Camera")
        position = [camera.position, camera.focal_point, camera.up]  # Plotter.camera_position
        expected = self.cli_image("--mesh", self.grid, *args[:6], "--size", "40")
        self.assertBitwiseEqual(pray.render(mesh, camera=position, size=40), expected,
                                "camera_position")

    def test_time_series(self):
        # the same grid at three times: the CLI's frames of run.pvd, and
        # pray.series' meshes (the geometry built once)
        points, cells, types, point_data, cell_data = self.arrays
        entries = []
        for t in range(3):
            data = dict(point_data)
            data["temperature"] = point_data["temperature"] * (1 + t) + t
            write_vtu(self.path(f"run_{t}.vtu"), points, cells, types, data, cell_data)
            entries.append(f'<DataSet timestep="{t * 0.5}" file="run_{t}.vtu"/>')
        pvd = self.path("run.pvd")
        with open(pvd, "w") as f:
            f.write('<VTKFile type="Collection"><Collection>' + "".join(entries) +
                    "</Collection></VTKFile>")
        pattern = self.path("t_%04d.exr")
        support.run_cli("render", *support.DEFAULT_TF_ARGS, "--mesh", pvd, "--field",
                        "temperature", "--size", "32", "--stride", "0", "--out", pattern, "--quiet")
        seen = []
        for f, (time, mesh) in enumerate(pray.series(pvd, field="temperature")):
            seen.append(time)
            image = pray.render(mesh, size=32)
            self.assertBitwiseEqual(image, pray.read_image(pattern % f), f"file {f}")
        self.assertEqual(seen, [0.0, 0.5, 1.0])

    def test_set_scalars_is_a_new_file_of_the_same_grid(self):
        points, cells, types, point_data, cell_data = self.arrays
        values = np.sin(7 * points[:, 0]) + points[:, 2]
        other = write_vtu(self.path("other.vtu"), points, cells, types,
                          {"temperature": values}, {})
        expected = self.cli_image("--mesh", other, "--size", "32")
        mesh = pray.Mesh(self.grid, field="temperature")
        pray.render(mesh, size=32)
        mesh.set_scalars(values)
        self.assertBitwiseEqual(pray.render(mesh, size=32), expected, "point values")
        self.assertEqual(mesh.info["setups"], 1)
        # cell values, for a mesh of arrays
        cell_values = np.cos(np.arange(len(types)))
        other = write_vtu(self.path("cells.vtu"), points, cells, types, {}, {"c": cell_values})
        expected = self.cli_image("--mesh", other, "--size", "32")
        mesh = pray.Mesh.from_arrays(points, cells, types, cell_data=cell_data)
        mesh.set_scalars(cell_values, cells=True, field="c")
        self.assertBitwiseEqual(pray.render(mesh, size=32), expected, "cell values")

    def test_tetrahedra_of_arrays(self):
        # an (m, 4) array of tetrahedra (each cube of a grid as the 6 of
        # Freudenthal's split, along its main diagonal) and its file
        points, _, _, point_data, _ = box_grid(3, 3, 3)
        n = 4  # points a side

        def pid(i, j, k):
            return i + n * (j + n * k)

        tets = []
        for k in range(3):
            for j in range(3):
                for i in range(3):
                    for a, b in ((0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)):
                        step1 = [0, 0, 0]
                        step1[a] = 1
                        step2 = list(step1)
                        step2[b] = 1
                        tets.append([pid(i, j, k), pid(i + step1[0], j + step1[1], k + step1[2]),
                                     pid(i + step2[0], j + step2[1], k + step2[2]),
                                     pid(i + 1, j + 1, k + 1)])
        tets = np.array(tets)
        offsets = np.arange(len(tets) + 1) * 4
        path = write_vtu(self.path("tets.vtu"), points, (tets.ravel(), offsets),
                         np.full(len(tets), 10), point_data, {})
        expected = self.cli_image("--mesh", path, "--size", "32")
        mesh = pray.Mesh.from_arrays(points, tets, point_data=point_data)
        self.assertBitwiseEqual(pray.render(mesh, size=32), expected, "tets")
        # VTK's flat [4, ids...] layout with cell types
        flat = np.column_stack([np.full(len(tets), 4), tets]).ravel()
        mesh = pray.Mesh.from_arrays(points, flat, np.full(len(tets), 10), point_data=point_data)
        self.assertBitwiseEqual(pray.render(mesh, size=32), expected, "flat cells")

if __name__ == "__main__":
    unittest.main()
