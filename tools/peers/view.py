"""pray's view and optical model, restated for the peers (VTK, ParaView).

Camera (host/view/camera.{h,cpp}):  R = Rx(rx) Ry(ry) Rz(rz) (eqs. 3.1-3.4), applied to row
vectors: screen = origin + scale * ((p - c) R)_xy, depth = ((p - c) R)_z (larger = nearer: the
viewer is at +z).  So the screen's x, y and z axes are the *columns* of R in world coordinates.
c = centre of the bounding box of the (float32) vertices, radius = largest vertex distance from c,
scale = half * 0.97 / radius rounded down to 4 significant bits, half = min(W, H) / 2, and c lands
on (floor(W/2) + 0.5, floor(H/2) + 0.5) in pixel units, y up (pixel (col, row) has its centre at
(col + 0.5, H - row - 0.5)).

VTK camera with the same picture: parallel projection, ParallelScale = (H / 2) / scale (half the
viewport height in world units), view-up = R[:, 1], direction of projection = -R[:, 2], and the
focal point f = c - dx R[:, 0] / scale - dy R[:, 1] / scale with dx = floor(W/2) + 0.5 - W/2 (VTK
puts f on the viewport centre W/2, pray puts c half a pixel right of it for even W).

Optical model: pray's extinction is a(s) = tf_alpha(s) * density per world unit, emission
rgb(s) a(s).  VTK's unstructured-grid integrators (vtkUnstructuredGridPreIntegration,
vtkUnstructuredGridPartialPreIntegration, used by the Bunyk and ZSweep mappers; the projected
tetrahedra mapper likewise) read the scalar opacity value o(s) as an attenuation per
ScalarOpacityUnitDistance d: tau(s) = o(s) / d, and the emission as colour * tau (Moreland and
Angel's model, which is Max's emission-absorption).  So o(s) = a(s) d reproduces pray exactly; we
take d = 1 / max(a) so that every o lies in [0, 1] (8-bit colour tables clamp above 1).  The
often-quoted 1 - exp(-a d) is the *regular-grid* ray casters' per-sample opacity correction, not
what these integrators do (the VTK sources, Rendering/Volume/
vtkUnstructuredGridPartialPreIntegration.cxx, GetTransferFunction: `opacity / unit_distance`).
"""
import math

import numpy as np

PRESETS = {
    "grey": [(0.0, 0.0, 0.0, 0.0, 0.0), (1.0, 1.0, 1.0, 1.0, 4.0)],
    "rainbow": [(0.00, 0.10, 0.00, 0.60, 0.0), (0.20, 0.00, 0.40, 1.00, 0.6),
                (0.40, 0.00, 0.90, 0.60, 1.2), (0.60, 0.60, 1.00, 0.00, 1.8),
                (0.80, 1.00, 0.60, 0.00, 2.6), (1.00, 1.00, 0.05, 0.00, 4.0)],
    "fire": [(0.00, 0.00, 0.00, 0.00, 0.0), (0.30, 0.50, 0.00, 0.00, 0.8),
             (0.60, 1.00, 0.35, 0.00, 2.0), (0.85, 1.00, 0.80, 0.10, 3.5),
             (1.00, 1.00, 1.00, 0.85, 5.0)],
}


def load_tf(spec):
    """Control points (s, r, g, b, a) of a preset name or a pray TF file."""
    if spec in PRESETS:
        return list(PRESETS[spec])
    pts = []
    for line in open(spec):
        line = line.split("#")[0].split()
        if line:
            pts.append(tuple(float(v) for v in line))
    return pts


def write_tf(points, path):
    with open(path, "w") as f:
        f.write("# s r g b a  (pray transfer function; a = extinction per world unit)\n")
        for p in points:
            f.write("%.6g %.6g %.6g %.6g %.6g\n" % p)


def rotation(rx, ry, rz):
    def c(t):
        return math.cos(math.radians(t))

    def s(t):
        return math.sin(math.radians(t))

    Rx = np.array([[1, 0, 0], [0, c(rx), -s(rx)], [0, s(rx), c(rx)]])
    Ry = np.array([[c(ry), 0, s(ry)], [0, 1, 0], [-s(ry), 0, c(ry)]])
    Rz = np.array([[c(rz), -s(rz), 0], [s(rz), c(rz), 0], [0, 0, 1]])
    return Rx @ Ry @ Rz


def round_down_bits(x, bits=4):
    m, e = math.frexp(x)
    q = 2.0 ** bits
    return math.ldexp(math.floor(m * q) / q, e)


def pray_camera(points, angles, width, height):
    """The camera pray fits for these vertices (points: (n, 3), any float type)."""
    p = np.asarray(points, dtype=np.float32).astype(np.float64)
    lo, hi = p.min(axis=0), p.max(axis=0)
    c = 0.5 * (lo + hi)
    radius = float(np.sqrt(((p - c) ** 2).sum(axis=1).max())) or 1.0
    half = 0.5 * min(width, height) * (1 - 0.03)
    scale = round_down_bits(half / radius, 4)
    R = rotation(*angles)
    dx = math.floor(width / 2.0) + 0.5 - width / 2.0
    dy = math.floor(height / 2.0) + 0.5 - height / 2.0
    focal = c - (dx / scale) * R[:, 0] - (dy / scale) * R[:, 1]
    return {
        "center": c.tolist(), "radius": radius, "scale": scale, "R": R.tolist(),
        "focal": focal.tolist(), "position": (focal + 4 * radius * R[:, 2]).tolist(),
        "view_up": R[:, 1].tolist(), "parallel_scale": 0.5 * height / scale,
        "clip": [2 * radius, 6 * radius],
    }


def vtk_opacity(tf_points, density):
    """(unit_distance d, [(s, r, g, b, o)]) with o = a * density * d in [0, 1]."""
    amax = max(p[4] for p in tf_points) * density
    d = 1.0 / amax if amax > 0 else 1.0
    return d, [(s, r, g, b, a * density * d) for s, r, g, b, a in tf_points]
