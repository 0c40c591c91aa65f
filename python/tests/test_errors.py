"""pray's errors as Python exceptions: the CLI's one-line messages."""

import os
import unittest

import numpy as np

import pray
import support


class Errors(support.TempDir):
    @classmethod
    def setUpClass(cls):
        cls.mesh = pray.scene("cube:4")

    def assertCliMessage(self, cli_args, **kwargs):
        expected = support.cli_error_line("--scene", "cube:4", *cli_args)
        with self.assertRaises(pray.InputError) as caught:
            pray.render(self.mesh, **kwargs)
        self.assertEqual(str(caught.exception), expected)

    def test_input_error_is_a_value_error(self):
        self.assertTrue(issubclass(pray.InputError, ValueError))

    def test_bad_options_carry_the_cli_message(self):
        self.assertCliMessage(["--tiles", "regular:0"], tiles="regular:0")
        self.assertCliMessage(["--density", "-1"], density=-1)
        self.assertCliMessage(["--backend", "gpu"], backend="gpu")
        self.assertCliMessage(["--integrator", "simpson"], integrator="simpson")
        self.assertCliMessage(["--p", "0.5"], p=0.5)
        self.assertCliMessage(["--step-cap", "-3"], step_cap=-3)
        self.assertCliMessage(["--width", "0"], size=(0, 10))
        self.assertCliMessage(["--camera-view-angle", "200"], camera={"view_angle": 200})
        self.assertCliMessage(["--camera-position", "1,2,3", "--rotate", "0,10,0"],
                              camera={"position": (1, 2, 3)}, rotate=(0, 10, 0))
        self.assertCliMessage(["--tf", "nope-no-such-map"], tf="nope-no-such-map")

    def test_bad_files_carry_the_cli_message(self):
        missing = self.path("missing.vtu")
        expected = support.cli_error_line("--mesh", missing)
        with self.assertRaises(pray.InputError) as caught:
            pray.Mesh(missing)
        self.assertEqual(str(caught.exception), expected)
        bad = self.path("bad.vtu")
        with open(bad, "w") as f:
            f.write("<VTKFile type='UnstructuredGrid'><UnstructuredGrid><Piece")
        expected = support.cli_error_line("--mesh", bad)
        with self.assertRaises(pray.InputError) as caught:
            pray.render(bad)
        self.assertEqual(str(caught.exception), expected)
        grid = support.write_vtu(self.path("grid.vtu"), *support.box_grid(2, 2, 2))
        expected = support.cli_error_line("--mesh", grid, "--field", "velocity:w")
        with self.assertRaises(pray.InputError) as caught:
            pray.Mesh(grid, field="velocity:w")
        self.assertEqual(str(caught.exception), expected)

    def test_unknown_and_misplaced_keywords(self):
        with self.assertRaises(TypeError) as caught:
            pray.render(self.mesh, densty=2)
        self.assertIn("--densty", str(caught.exception))
        with self.assertRaises(TypeError) as caught:
            pray.render(self.mesh, out="x.png")
        self.assertIn("pray.save", str(caught.exception))
        with self.assertRaises(TypeError):
            pray.render(self.mesh, camera={"eye": (1, 2, 3)})
        with self.assertRaises(TypeError) as caught:
            pray.render(self.mesh, background=(1, 1, 1))
        self.assertIn("pray.save", str(caught.exception))
        with self.assertRaises(NotImplementedError):
            pray.render(self.mesh, opacity="sigmoid")

    def test_a_mesh_keeps_its_build_options(self):
        with self.assertRaises(ValueError) as caught:
            pray.render(self.mesh, clim=(0, 1))
        self.assertIn("set_scalars", str(caught.exception))

    def test_bad_arrays(self):
        points = np.zeros((4, 3))
        with self.assertRaises(pray.InputError) as caught:
            pray.Mesh.from_arrays(points, np.array([[0, 1, 2, 7]]))
        self.assertEqual(str(caught.exception),
                         "arrays: connectivity: value 3: vertex index 7 out of range [0, 4)")
        with self.assertRaises(pray.InputError) as caught:
            pray.Mesh.from_arrays(points, np.array([[0, 1, 2, 3]]),
                                  point_data={"t": np.zeros(3)})
        self.assertIn("point array 't' has 3 tuples for 4 points", str(caught.exception))
        points[1, 0] = np.nan
        with self.assertRaises(pray.InputError) as caught:
            pray.Mesh.from_arrays(points, np.array([[0, 1, 2, 3]]))
        self.assertIn("NaN coordinate", str(caught.exception))

    def test_save_refuses_an_unknown_extension(self):
        with self.assertRaises(RuntimeError) as caught:
            pray.save(np.zeros((2, 2, 4), np.float32), self.path("x.jpg"))
        self.assertIn(".jpg", str(caught.exception))

    def test_a_time_series_is_not_one_mesh(self):
        with self.assertRaises(pray.InputError) as caught:
            pray.Mesh(os.path.join(self.dir, "run_%04d.vtu"))
        self.assertIn("pray.series", str(caught.exception))


if __name__ == "__main__":
    unittest.main()
