"""Ctrl-C stops a long render between tiles, and the GIL is free meanwhile."""

import os
import signal
import threading
import time
import unittest

import pray

# A frame of several seconds on any machine this runs on: the reference
# backend (double precision quadrature) over a large image.
LONG = dict(size=(1600, 1600), backend="reference", tiles="regular:16", devices=1)


class Interrupt(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.mesh = pray.scene("shell:24")

    def test_ctrl_c_stops_the_render(self):
        started = time.monotonic()
        timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
        timer.start()
        with self.assertRaises(KeyboardInterrupt):
            pray.render(self.mesh, **LONG)
        stopped = time.monotonic() - started
        timer.join()
        # A tile of the 256 lasts well under a second; the whole frame many.
        self.assertLess(stopped, 3.0)
        # The mesh renders again afterwards.
        image = pray.render(self.mesh, size=16)
        self.assertEqual(image.shape, (16, 16, 4))

    def test_ctrl_c_stops_an_opencl_render(self):
        if pray._pray.opencl_platform() == "no OpenCL":
            self.skipTest("no OpenCL platform here")
        options = dict(backend="opencl", integrator="exact", tiles="regular:16", devices=1)
        pray.render(self.mesh, size=16, **options)  # its kernels built (and cached) first
        started = time.monotonic()
        timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT))
        timer.start()
        with self.assertRaises(KeyboardInterrupt):
            pray.render(self.mesh, size=(2400, 2400), **options)
        stopped = time.monotonic() - started
        timer.join()
        # A batch of tiles lasts about a second; the whole frame over ten.
        self.assertLess(stopped, 5.0)

    def test_python_threads_run_while_it_renders(self):
        ticks = []
        done = threading.Event()

        def tick():
            while not done.is_set():
                ticks.append(time.monotonic())
                time.sleep(0.01)

        thread = threading.Thread(target=tick)
        started = time.monotonic()
        thread.start()
        try:
            pray.render(self.mesh, size=(400, 400), backend="reference", devices=1)
        finally:
            ended = time.monotonic()
            done.set()
            thread.join()
        during = [t for t in ticks if started + 0.1 < t < ended - 0.05]
        self.assertGreater(ended - started, 0.3, "the render was too short to tell")
        self.assertGreater(len(during), 5, "the other thread did not run during the render")


if __name__ == "__main__":
    unittest.main()
