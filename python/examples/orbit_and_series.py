#!/usr/bin/env python3
"""A time series and an orbit of a pyvista data set, rendered by pray.

    python3 python/examples/orbit_and_series.py [OUT_DIR] [--size N] [--steps N]

The data set is a 3D grid (pyvista.ImageData: voxels, which pray splits
into tetrahedra) whose scalar is a Gaussian pulse travelling through it.
The pray.Mesh is built once: the time series gives it new values at each
step (Mesh.set_scalars: nothing is built again), and the orbit turns a
pyvista camera about the data, frame after frame on the same mesh, backend
and plan.  The frames go to OUT_DIR (default out/python_example) as PNG.
Without pyvista the same grid is made from NumPy arrays (Mesh.from_arrays).
"""

import argparse
import os
import time

import numpy as np

import pray

N = 24  # points along each side of the grid


def pulse(points, t):
    """The scalar at time t in [0, 1]: a pulse crossing the grid along x over
    a faint ramp in z (so that the grid shows too)."""
    centre = np.array([0.15 + 0.7 * t, 0.5, 0.5 + 0.2 * np.sin(2 * np.pi * t)])
    bump = np.exp(-np.sum((points - centre) ** 2, axis=1) / 0.02)
    return 0.3 * points[:, 2] + 0.7 * bump


def grid():
    """(mesh source, point coordinates): a pyvista data set, or arrays."""
    try:
        import pyvista
    except ImportError:
        pyvista = None
    if pyvista is not None:
        data = pyvista.ImageData(dimensions=(N, N, N), spacing=(1 / (N - 1),) * 3)
        data.point_data["pulse"] = pulse(data.points, 0.0)
        return data, np.asarray(data.points)
    axis = np.linspace(0, 1, N)
    z, y, x = np.meshgrid(axis, axis, axis, indexing="ij")
    points = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    ids = np.arange(N ** 3).reshape(N, N, N)  # [k, j, i]
    c = ids[:-1, :-1, :-1].ravel()
    hexes = np.column_stack([c, c + 1, c + 1 + N, c + N, c + N * N, c + 1 + N * N,
                             c + 1 + N + N * N, c + N + N * N])
    return ("arrays", points, hexes), points


def camera():
    """A perspective camera looking at the grid's centre from the front, above."""
    fields = {"position": (1.3, -2.9, 2.2), "focal_point": (0.5, 0.5, 0.45), "view_up": (0, 0, 1),
              "view_angle": 30.0}
    try:
        import pyvista
    except ImportError:
        return fields
    c = pyvista.Camera()
    c.position, c.focal_point, c.up = fields["position"], fields["focal_point"], fields["view_up"]
    c.view_angle = fields["view_angle"]
    return c


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", default=os.path.join("out", "python_example"))
    parser.add_argument("--size", type=int, default=480, help="image side (pixels)")
    parser.add_argument("--steps", type=int, default=12, help="time steps and orbit frames")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)

    source, points = grid()
    started = time.perf_counter()
    if isinstance(source, tuple):
        _, xyz, hexes = source
        mesh = pray.Mesh.from_arrays(xyz, hexes, point_data={"pulse": pulse(xyz, 0.0)},
                                     clim=(0, 1))
    else:
        mesh = pray.Mesh(source, field="pulse", clim=(0, 1))
    print(f"{mesh} built in {time.perf_counter() - started:.2f} s")
    view = camera()
    options = dict(size=args.size, cmap="fire", density=3)
    white = (1, 1, 1)

    # The time series: new values on the same grid each step.
    for step in range(args.steps):
        t = step / max(1, args.steps - 1)
        mesh.set_scalars(pulse(points, t), range=(0, 1))
        started = time.perf_counter()
        image = pray.render(mesh, camera=view, **options)
        took = time.perf_counter() - started
        pray.save(image, os.path.join(args.out, f"series_{step:02d}.png"),
                  background=white)
        print(f"series step {step}: t = {t:.2f}, {took * 1e3:.0f} ms")

    # The orbit: the camera turned about its view up, 360 degrees in all.
    mesh.set_scalars(pulse(points, 0.5), range=(0, 1))
    for frame in range(args.steps):
        started = time.perf_counter()
        image = pray.render(mesh, camera=view, stride=360 / args.steps, frame=frame, **options)
        took = time.perf_counter() - started
        pray.save(image, os.path.join(args.out, f"orbit_{frame:02d}.png"),
                  background=white)
        print(f"orbit frame {frame}: {took * 1e3:.0f} ms")
    print(f"{2 * args.steps} frames in {args.out}; backend and plan set up "
          f"{mesh.info['setups']} time(s)")


if __name__ == "__main__":
    main()
