#!/usr/bin/env python3
"""Generates pray's evaluation datasets into out/datasets/ (nothing is downloaded).

    /usr/bin/python3 datasets/generate.py                      # every family, --size small
    /usr/bin/python3 datasets/generate.py --size medium delta bracket wavelet
    /usr/bin/python3 datasets/generate.py --tets 2000000 knot  # an explicit target
    /usr/bin/python3 datasets/generate.py --list

Families (datasets/README.md has the details and the sizes measured):
  structured volumes, a structured grid of hexahedra split into tetrahedra (--split 6: Kuhn
  split around the main diagonal; --split 5: five tets, alternating parity) — written as tets so
  that pray and VTK read the same cells:
    cube     pray's cube:N scene on [-1,1]^3 (three Gaussian blobs + a ramp), cube-N.vtk
    delta    a delta wing's leading-edge vortex pair above a stretched grid (|u| of two
             Lamb-Oseen vortices in a free stream), like the dissertation's Delta
    post     an O-grid around a cylindrical post in cross flow (potential-flow speed plus a
             von Karman wake), non-convex (the post is a hole), like Post
    torso    a torso-shaped body with a heart cavity and lungs cut out, scalar = potential of a
             current dipole at the heart (harmonic in free space), like Torso
  CAD parts meshed by Gmsh (python3-gmsh, OpenCASCADE geometry built here) or TetGen (the
  knot: a tube surface generated here, `tetgen -pq1.4a`), scalar = steady heat
  conduction solved on the mesh itself (linear P1 finite elements, Dirichlet temperatures on the
  named surfaces, insulated elsewhere; scipy conjugate gradients):
    bracket  an L bracket with two bolt bores in the base and a shaft bore in the upright
             (shaft at 1, bolts at 0)
    plate    a perforated plate, 5x4 holes (left edge at 1, right edge at 0)
    knot     a trefoil torus-knot tube (a hot and a cold patch half the tube apart)
  VTK's own volume-test data set:
    wavelet  vtkRTAnalyticSource (RTData) through vtkDataSetTriangleFilter (5 tets per voxel)

Every generator is deterministic (fixed --seed, default 7: the Gmsh random seed and the seeded
parameters of the fields).  Sizes: --size small ~100 K tets, medium ~1 M, large ~5 M (CAD
parts: large = 2 M; Gmsh needs minutes per million tets on one core).
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from prayvtk import compact, orient_positive, write_vtk  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SIZES = {"small": 100_000, "medium": 1_000_000, "large": 5_000_000}
CAD_LARGE = 2_000_000
FAMILIES = ["cube", "delta", "post", "torso", "bracket", "plate", "knot", "wavelet"]


def log(msg):
    print("generate: " + msg, flush=True)


# --------------------------------------------------------------------------------------------
# Structured grids split into tetrahedra
# --------------------------------------------------------------------------------------------

# Hexahedron corners indexed by bits: corner c = dx + 2 dy + 4 dz.
KUHN6 = np.array([[0, 1, 3, 7], [0, 3, 2, 7], [0, 2, 6, 7],
                  [0, 6, 4, 7], [0, 4, 5, 7], [0, 5, 1, 7]])
FIVE_EVEN = np.array([[1, 2, 4, 7], [0, 1, 2, 4], [3, 1, 2, 7], [5, 1, 4, 7], [6, 2, 4, 7]])
FIVE_ODD = np.array([[0, 3, 5, 6], [1, 0, 3, 5], [2, 0, 3, 6], [4, 0, 5, 6], [7, 3, 5, 6]])


def grid_tets(shape, mask=None, split=6, wrap=(False, False, False)):
    """Tetrahedra of an ni x nj x nk grid of hexahedra (cells where mask is True).

    Nodes are numbered i + (ni+1) (j + (nj+1) k) over the full (ni+1)(nj+1)(nk+1) lattice; an
    axis with wrap=True joins its last layer of cells to node layer 0 (the caller then ignores
    the duplicate last node layer).  Both splits are conforming: shared faces get the same
    diagonal on both sides (split 5 needs an even cell count along wrapped axes)."""
    ni, nj, nk = shape
    if mask is None:
        mask = np.ones(shape, dtype=bool)
    ii, jj, kk = np.nonzero(mask)
    corners = []
    for c in range(8):
        dx, dy, dz = c & 1, (c >> 1) & 1, (c >> 2) & 1
        i2, j2, k2 = ii + dx, jj + dy, kk + dz
        if wrap[0]:
            i2 = i2 % ni
        if wrap[1]:
            j2 = j2 % nj
        if wrap[2]:
            k2 = k2 % nk
        corners.append(i2 + (ni + 1) * (j2 + (nj + 1) * k2))
    corners = np.stack(corners, axis=1).astype(np.int64)  # (cells, 8)
    if split == 6:
        tets = corners[:, KUHN6].reshape(-1, 4)
    elif split == 5:
        if any(w and n % 2 for w, n in zip(wrap, shape)):
            raise ValueError("--split 5 needs an even number of cells along a wrapped axis")
        even = ((ii + jj + kk) % 2 == 0)
        tets = np.concatenate([corners[even][:, FIVE_EVEN].reshape(-1, 4),
                               corners[~even][:, FIVE_ODD].reshape(-1, 4)])
    else:
        raise ValueError("split must be 5 or 6")
    return tets


def lattice(xs, ys, zs):
    """Points of the tensor lattice, x fastest (matching grid_tets' numbering)."""
    z, y, x = np.meshgrid(zs, ys, xs, indexing="ij")
    return np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)


def cube_counts(target, split, fraction=1.0):
    """Cells per axis of a cube grid giving ~target tets when `fraction` of cells are kept."""
    return max(2, int(round((target / (split * fraction)) ** (1 / 3))))


def gen_cube(target, split, seed, n=None):
    n = n or cube_counts(target, split)
    t = np.linspace(-1, 1, n + 1)
    pts = lattice(t, t, t)
    x, y, z = pts.T

    def blob(dx, dy, dz, s):
        return np.exp(-(dx * dx + dy * dy + dz * dz) / (s * s))

    # Exactly pray's cube:N field (host/mesh/scenes.cpp).
    f = (blob(x - 0.35, y - 0.25, z, 0.45) + 0.8 * blob(x + 0.4, y + 0.3, z - 0.2, 0.35)
         + 0.6 * blob(x + 0.1, y - 0.55, z + 0.45, 0.3) + 0.1 * (x + 1))
    tets = grid_tets((n, n, n), split=split)
    return pts, tets, f, "f", "cube-%d" % n


def gen_delta(target, split, seed):
    # Box around a delta wing (apex at the origin, chord 1, sweep 65 deg), long in x.  The grid
    # is stretched towards the wing plane z = 0 and the symmetry plane y = 0.
    rng = np.random.default_rng(seed)
    aspect = np.array([2.0, 1.0, 0.6])
    base = (target / (split * aspect.prod())) ** (1 / 3)
    ni, nj, nk = (max(4, int(round(base * a))) for a in aspect)

    def stretched(n, lo, hi, centre, beta):
        u = np.linspace(-1, 1, n + 1)
        s = np.sinh(beta * u) / np.sinh(beta)
        return np.where(s < 0, centre + (centre - lo) * s, centre + (hi - centre) * s)

    xs = np.linspace(-0.3, 2.2, ni + 1)
    ys = stretched(nj, -1.0, 1.0, 0.0, 1.6)
    zs = stretched(nk, -0.4, 0.8, 0.0, 1.8)
    pts = lattice(xs, ys, zs)
    x, y, z = pts.T
    sweep = math.radians(65)
    half = np.tan(math.pi / 2 - sweep)  # half-span per unit chord
    xe = np.clip(x, 0, None)
    u = np.full_like(x, 1.0)  # free stream along +x
    v = np.zeros_like(x)
    w = np.zeros_like(x)
    gamma = 0.9 + 0.1 * rng.random()
    for side in (-1, 1):
        yc = side * 0.62 * half * np.minimum(xe, 1.0 + 0.3 * (xe - 1.0).clip(0))
        zc = 0.12 * np.minimum(xe, 1.0) + 0.05 * (xe - 1.0).clip(0)
        rc = 0.03 + 0.07 * xe
        strength = gamma * np.tanh(4 * xe) * side
        dy, dz = y - yc, z - zc
        r2 = dy * dy + dz * dz + 1e-12
        vt = strength / (2 * np.pi) * (1 - np.exp(-r2 / (rc * rc))) / r2
        v += -vt * dz
        w += vt * dy
        u += 0.6 * np.exp(-r2 / (4 * rc * rc)) * np.tanh(4 * xe)  # axial core jet
    # The wing's boundary layer and wake: a velocity deficit near z = 0 behind the leading edge.
    on_wing = (x > 0) & (np.abs(y) < half * np.minimum(x, 1.0))
    u -= 0.5 * on_wing * np.exp(-(z / (0.02 + 0.02 * xe)) ** 2)
    speed = np.sqrt(u * u + v * v + w * w)
    tets = grid_tets((ni, nj, nk), split=split)
    return pts, tets, speed, "speed", None


def gen_post(target, split, seed):
    # O-grid: r from the post radius to the outer radius (geometric), theta periodic, z.
    a, R, H = 0.15, 1.5, 1.2
    nr0 = (target / (split * 3.0 * 1.0)) ** (1 / 3)
    nr = max(3, int(round(nr0)))
    nt = max(8, 2 * int(round(1.5 * nr0)))
    nz = max(2, int(round(0.6 * nr0)))
    while split * nr * nt * nz < 0.9 * target:
        nr += 1
        nt += 2
    q = (R / a) ** (1 / nr)
    rs = a * q ** np.arange(nr + 1)
    ts = np.linspace(0, 2 * np.pi, nt + 1)
    zs = np.linspace(0, H, nz + 1)
    z, t, r = np.meshgrid(zs, ts, rs, indexing="ij")
    pts = np.stack([(r * np.cos(t)).ravel(), (r * np.sin(t)).ravel(), z.ravel()], axis=1)
    x, y, zz = pts.T
    rr = np.hypot(x, y)
    th = np.arctan2(y, x)
    # Potential flow around a cylinder: |u| = sqrt(1 + a^4/r^4 - 2 a^2 cos(2 theta) / r^2).
    speed = np.sqrt(np.clip(1 + a ** 4 / rr ** 4 - 2 * a * a * np.cos(2 * th) / rr ** 2, 0, None))
    # A von Karman wake behind the post (x > 0), decaying downstream, varying along the post.
    xd = np.clip(x, 0, None)
    wake = (np.exp(-(y / (a + 0.15 * xd)) ** 2) * (1 - np.exp(-xd / a))
            * (0.6 * np.sin(2 * np.pi * xd / (5 * a) + 3 * zz / H) * np.exp(-xd / 1.5)))
    f = speed - 0.4 * wake * np.exp(-(y / (a + 0.1 * xd)) ** 2) + 0.15 * np.cos(np.pi * zz / H)
    tets = grid_tets((nr, nt, nz), split=split, wrap=(False, True, False))
    pts, tets, f = compact(pts, tets, f)
    return pts, tets, f, "f", None


def gen_torso(target, split, seed):
    rng = np.random.default_rng(seed)
    # Bounding box of the torso; keep fraction ~0.55 of its cells.
    ext = np.array([0.8, 0.5, 1.4])  # half-widths x, y and height z
    frac = 0.44
    base = (target / (split * frac * ext.prod() / ext.min() ** 3)) ** (1 / 3)
    ni, nj, nk = (max(4, int(round(base * e / ext.min()))) for e in ext)
    xs = np.linspace(-ext[0], ext[0], ni + 1)
    ys = np.linspace(-ext[1], ext[1], nj + 1)
    zs = np.linspace(0, ext[2], nk + 1)
    # Cell centres decide what is kept.
    cz, cy, cx = np.meshgrid(0.5 * (zs[1:] + zs[:-1]), 0.5 * (ys[1:] + ys[:-1]),
                             0.5 * (xs[1:] + xs[:-1]), indexing="ij")
    zz = cz / ext[2]
    half_x = 0.55 + 0.2 * np.clip((zz - 0.55) / 0.35, 0, 1) ** 0.7 - 0.08 * np.exp(-((zz - 0.45) / 0.1) ** 2)
    half_x = np.where(zz > 0.9, half_x * np.sqrt(np.clip(1 - ((zz - 0.9) / 0.1) ** 2, 0, 1)), half_x)
    half_y = 0.36 + 0.06 * np.clip((zz - 0.5) / 0.4, 0, 1)
    body = (cx / half_x) ** 4 + (cy / half_y) ** 2 < 1
    heart_c = np.array([0.12, -0.08, 0.62 * ext[2]])
    heart = ((cx - heart_c[0]) / 0.17) ** 2 + ((cy - heart_c[1]) / 0.14) ** 2 + \
            ((cz - heart_c[2]) / 0.16) ** 2 < 1
    lungs = np.zeros_like(body)
    for side in (-1, 1):
        lungs |= ((cx - side * 0.32) / 0.18) ** 2 + ((cy + 0.02) / 0.2) ** 2 + \
                 ((cz - 0.72 * ext[2]) / 0.3) ** 2 < 1
    mask = body & ~heart & ~lungs
    mask = mask.transpose(2, 1, 0)  # (i, j, k)
    pts = lattice(xs, ys, zs)
    # Potential of a current dipole at the heart, p tilted like the heart's electrical axis.
    tilt = math.radians(55 + 5 * rng.random())
    p = np.array([math.sin(tilt) * 0.8, -0.3, -math.cos(tilt)])
    d = pts - heart_c
    r = np.linalg.norm(d, axis=1) + 1e-9
    f = (d @ p) / r ** 3
    f = np.arcsinh(f / 2.0)  # compress the 1/r^2 singularity the way ECG maps are shown
    tets = grid_tets((ni, nj, nk), mask=mask, split=split)
    pts, tets, f = compact(pts, tets, f)
    return pts, tets, f, "potential", None


# --------------------------------------------------------------------------------------------
# CAD parts: Gmsh + steady heat conduction
# --------------------------------------------------------------------------------------------

def heat_solve(points, tets, hot, cold, tol=1e-9):
    """Steady heat conduction -div(grad T) = 0, T = 1 on `hot`, 0 on `cold` (node masks),
    insulated elsewhere; linear tetrahedral finite elements, Jacobi-preconditioned CG."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    p = points[tets]  # (m, 4, 3)
    M = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0], p[:, 3] - p[:, 0]], axis=2)
    det = np.linalg.det(M)
    vol = np.abs(det) / 6.0
    Minv = np.linalg.inv(M)  # rows = gradients of barycentric coordinates 1..3
    g = np.concatenate([-Minv.sum(axis=1, keepdims=True), Minv], axis=1)  # (m, 4, 3)
    ke = np.einsum("mik,mjk->mij", g, g) * vol[:, None, None]
    n = len(points)
    rows = np.repeat(tets, 4, axis=1).ravel()
    cols = np.tile(tets, (1, 4)).ravel()
    K = sp.csr_matrix((ke.ravel(), (rows, cols)), shape=(n, n))
    fixed = hot | cold
    T = np.zeros(n)
    T[hot] = 1.0
    free = ~fixed
    Kff = K[free][:, free]
    rhs = -K[free][:, fixed] @ T[fixed]
    diag = Kff.diagonal()
    pre = spla.LinearOperator(Kff.shape, matvec=lambda x: x / diag)
    try:
        sol, info = spla.cg(Kff, rhs, rtol=tol, maxiter=20000, M=pre)
    except TypeError:  # scipy < 1.12
        sol, info = spla.cg(Kff, rhs, tol=tol, maxiter=20000, M=pre)
    if info != 0:
        log("warning: CG did not converge (info %d)" % info)
    T[free] = sol
    return np.clip(T, 0.0, 1.0)


def gmsh_mesh(build, target, seed, name):
    """Builds the OCC geometry with build(occ), calibrates the mesh size on a coarse mesh and
    meshes it to ~target tetrahedra.  Returns points (n, 3) and tets (m, 4), 0-based."""
    import gmsh

    def run(h):
        gmsh.initialize()
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add(name)
        build(gmsh.model.occ)
        gmsh.model.occ.synchronize()
        gmsh.option.setNumber("Mesh.RandomSeed", seed)
        gmsh.option.setNumber("Mesh.MeshSizeMax", h)
        gmsh.option.setNumber("Mesh.MeshSizeMin", 0.25 * h)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 16)
        gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 1)
        gmsh.option.setNumber("Mesh.Algorithm3D", 1)  # Delaunay
        gmsh.option.setNumber("Mesh.Optimize", 1)
        gmsh.model.mesh.generate(3)
        tags, coords, _ = gmsh.model.mesh.getNodes()
        etypes, _, enodes = gmsh.model.mesh.getElements(3)
        gmsh.finalize()
        tet_nodes = np.concatenate([enodes[i] for i, t in enumerate(etypes) if t == 4])
        order = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
        order[tags.astype(np.int64)] = np.arange(len(tags))
        tets = order[tet_nodes.astype(np.int64)].reshape(-1, 4)
        pts = coords.reshape(-1, 3)
        pts, tets = compact(pts, tets)
        return pts, tets

    # Calibrate: tets ~ 1/h^3.  A coarse mesh first, then at most 3 corrections (an
    # intermediate step at 1/8 of the target when the first guess is far off).
    h = build.size / 10.0
    pts, tets = run(h)
    for _ in range(4):
        ratio = len(tets) / float(target)
        if 0.85 < ratio < 1.2:
            break
        aim = target / 8.0 if ratio < 1 / 40.0 else float(target)
        h = h * (len(tets) / aim) ** (1 / 3)
        t0 = time.time()
        pts, tets = run(h)
        log("  %s: h = %.4g -> %d tets (%.1f s)" % (name, h, len(tets), time.time() - t0))
    return pts, tets


def near_cylinder(points, centre, axis, radius, tol):
    d = points - np.asarray(centre)
    a = np.asarray(axis, dtype=float)
    a /= np.linalg.norm(a)
    radial = d - np.outer(d @ a, a)
    return np.abs(np.linalg.norm(radial, axis=1) - radius) < tol


def gen_bracket(target, split, seed):
    # L bracket: base 4 x 2 x 0.4, upright 0.5 x 2 x 2.5, a rib, two bolt bores in the base
    # (with counterbores) and a shaft bore through the upright.
    bores = [((2.4, 1.0), 0.25), ((3.4, 1.0), 0.25)]
    shaft = ((1.0, 1.7), 0.45)  # (y, z) of the upright's bore

    def build(occ):
        base = occ.addBox(0, 0, 0, 4, 2, 0.4)
        upright = occ.addBox(0, 0, 0, 0.5, 2, 2.5)
        rib = occ.addWedge(0.5, 0.85, 0.4, 1.2, 0.3, 1.4)
        body, _ = occ.fuse([(3, base)], [(3, upright), (3, rib)])
        cutters = []
        for (x, y), r in bores:
            cutters.append((3, occ.addCylinder(x, y, -0.1, 0, 0, 0.6, r)))
            cutters.append((3, occ.addCylinder(x, y, 0.28, 0, 0, 0.3, 1.6 * r)))
        cutters.append((3, occ.addCylinder(-0.1, shaft[0][0], shaft[0][1], 0.7, 0, 0,
                                           shaft[1])))
        occ.cut(body, cutters)

    build.size = 4.0
    pts, tets = gmsh_mesh(build, target, seed, "bracket")
    tol = 0.02 * 0.25
    hot = near_cylinder(pts, (0, shaft[0][0], shaft[0][1]), (1, 0, 0), shaft[1], tol)
    hot &= pts[:, 0] < 0.55
    cold = np.zeros(len(pts), dtype=bool)
    for (x, y), r in bores:
        cold |= near_cylinder(pts, (x, y, 0), (0, 0, 1), r, tol) & (pts[:, 2] < 0.29)
    f = heat_solve(pts, tets, hot, cold)
    return pts, tets, f, "temperature", None


def gen_plate(target, split, seed):
    L, W, T = 4.0, 3.0, 0.3
    holes = []
    for i in range(5):
        for j in range(4):
            r = 0.16 + 0.08 * ((i + 2 * j) % 3)
            holes.append((0.55 + 0.72 * i, 0.45 + 0.7 * j, r))

    def build(occ):
        plate = occ.addBox(0, 0, 0, L, W, T)
        cutters = [(3, occ.addCylinder(x, y, -0.1, 0, 0, T + 0.2, r)) for x, y, r in holes]
        occ.cut([(3, plate)], cutters)

    build.size = 4.0
    pts, tets = gmsh_mesh(build, target, seed, "plate")
    eps = 1e-6 * L
    hot = pts[:, 0] < eps
    cold = pts[:, 0] > L - eps
    f = heat_solve(pts, tets, hot, cold)
    return pts, tets, f, "temperature", None


def trefoil(t, R=2.0, r=0.9):
    # (2,3) torus knot on a torus of radii R, r.
    return np.stack([(R + r * np.cos(3 * t)) * np.cos(2 * t),
                     (R + r * np.cos(3 * t)) * np.sin(2 * t),
                     r * np.sin(3 * t)], axis=-1)


def tube_surface(curve_fn, radius, n_along, n_around):
    """Closed triangulated surface of a tube of `radius` around the closed curve curve_fn(t),
    t in [0, 2 pi): rotation-minimising frames (double reflection), with the holonomy twist
    spread evenly so that the tube closes.  Returns points (n, 3), triangles (m, 3) (outward)."""
    t = np.linspace(0, 2 * np.pi, n_along, endpoint=False)
    c = curve_fn(t)
    tan = curve_fn(t + 1e-6) - curve_fn(t - 1e-6)
    tan /= np.linalg.norm(tan, axis=1, keepdims=True)
    normals = np.zeros_like(c)
    ref = np.array([0, 0, 1.0]) if abs(tan[0, 2]) < 0.9 else np.array([1.0, 0, 0])
    r = np.cross(tan[0], ref)
    normals[0] = r / np.linalg.norm(r)

    def transport(r0, i, j):  # double reflection from sample i to sample j
        v1 = c[j] - c[i]
        c1 = v1 @ v1
        rl = r0 - (2 / c1) * (v1 @ r0) * v1
        tl = tan[i] - (2 / c1) * (v1 @ tan[i]) * v1
        v2 = tan[j] - tl
        c2 = v2 @ v2
        return rl - (2 / c2) * (v2 @ rl) * v2 if c2 > 1e-30 else rl

    for i in range(1, n_along):
        normals[i] = transport(normals[i - 1], i - 1, i)
    closing = transport(normals[-1], n_along - 1, 0)
    b0 = np.cross(tan[0], normals[0])
    twist = math.atan2(closing @ b0, closing @ normals[0])
    binormals = np.cross(tan, normals)
    ang = -twist * np.arange(n_along) / n_along
    nrm = np.cos(ang)[:, None] * normals + np.sin(ang)[:, None] * binormals
    bin_ = np.cross(tan, nrm)
    phi = np.linspace(0, 2 * np.pi, n_around, endpoint=False)
    pts = (c[:, None, :] + radius * (np.cos(phi)[None, :, None] * nrm[:, None, :]
                                     + np.sin(phi)[None, :, None] * bin_[:, None, :]))
    pts = pts.reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n_along), np.arange(n_around), indexing="ij")
    i, j = i.ravel(), j.ravel()
    v00 = i * n_around + j
    v10 = ((i + 1) % n_along) * n_around + j
    v11 = ((i + 1) % n_along) * n_around + (j + 1) % n_around
    v01 = i * n_around + (j + 1) % n_around
    tris = np.concatenate([np.stack([v00, v10, v11], 1), np.stack([v00, v11, v01], 1)])
    return pts, tris


def tetgen_mesh(points, tris, max_volume, workdir, name, seed):
    """Tetrahedralises a closed surface with TetGen (-p: PLC, -q1.4: quality, -a: volume)."""
    os.makedirs(workdir, exist_ok=True)
    base = os.path.join(workdir, name)
    with open(base + ".smesh", "w") as f:
        f.write("%d 3 0 0\n" % len(points))
        np.savetxt(f, np.column_stack([np.arange(len(points)), points]), fmt="%d %.12g %.12g %.12g")
        f.write("%d 0\n" % len(tris))
        np.savetxt(f, np.column_stack([np.full(len(tris), 3), tris]), fmt="%d")
        f.write("0\n0\n")
    cmd = ["tetgen", "-pq1.4a%.6gzQ" % max_volume, base + ".smesh"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("tetgen failed: %s" % (r.stderr or r.stdout).strip()[-300:])
    node = np.loadtxt(base + ".1.node", skiprows=1, comments="#")
    ele = np.loadtxt(base + ".1.ele", skiprows=1, comments="#", dtype=np.int64)
    pts = node[:, 1:4]
    first = int(node[0, 0])
    tets = ele[:, 1:5] - first
    for ext in (".smesh", ".1.node", ".1.ele", ".1.face", ".1.edge"):
        if os.path.exists(base + ext):
            os.remove(base + ext)
    return pts, tets


def gen_knot(target, split, seed, workdir):
    # A trefoil (2,3 torus knot) tube: surface generated here, volume meshed by TetGen.
    tube = 0.35
    t = np.linspace(0, 2 * np.pi, 4000)
    length = float(np.sum(np.linalg.norm(np.diff(trefoil(t), axis=0), axis=1)))
    volume = np.pi * tube * tube * length

    def mesh(h):
        n_around = max(12, int(round(2 * np.pi * tube / h)))
        n_along = max(3 * n_around, int(round(length / h)))
        sp, st = tube_surface(trefoil, tube, n_along, n_around)
        return tetgen_mesh(sp, st, 0.118 * h ** 3 * 1.2, workdir, "knot", seed)

    h = (volume / (0.118 * target)) ** (1 / 3)
    pts, tets = mesh(h)
    for _ in range(2):
        ratio = len(tets) / float(target)
        if 0.85 < ratio < 1.2:
            break
        h *= ratio ** (1 / 3)
        pts, tets = mesh(h)
        log("  knot: h = %.4g -> %d tets" % (h, len(tets)))
    hot_c, cold_c = trefoil(np.array([0.0]))[0], trefoil(np.array([np.pi]))[0]
    hot = np.linalg.norm(pts - hot_c, axis=1) < 0.6 * tube
    cold = np.linalg.norm(pts - cold_c, axis=1) < 0.6 * tube
    if not hot.any() or not cold.any():
        raise RuntimeError("knot: no mesh nodes in the hot/cold patches")
    f = heat_solve(pts, tets, hot, cold)
    return pts, tets, f, "temperature", None


# --------------------------------------------------------------------------------------------
# VTK wavelet
# --------------------------------------------------------------------------------------------

def gen_wavelet(target, split, seed, out_path):
    from vtkmodules.vtkImagingCore import vtkRTAnalyticSource
    from vtkmodules.vtkFiltersGeneral import vtkDataSetTriangleFilter
    from vtkmodules.vtkIOLegacy import vtkUnstructuredGridWriter

    # 5 tets per voxel: (2n)^3 voxels.
    n = max(2, int(round((target / 5.0) ** (1 / 3) / 2)))
    src = vtkRTAnalyticSource()
    src.SetWholeExtent(-n, n, -n, n, -n, n)
    tri = vtkDataSetTriangleFilter()
    tri.SetInputConnection(src.GetOutputPort())
    tri.Update()
    grid = tri.GetOutput()
    grid.GetPointData().SetActiveScalars("RTData")
    w = vtkUnstructuredGridWriter()
    w.SetFileName(out_path)
    w.SetInputData(grid)
    w.SetFileTypeToBinary()  # VTK >= 9 writes the 5.1 layout (OFFSETS/CONNECTIVITY)
    w.Write()
    return grid.GetNumberOfCells()


# --------------------------------------------------------------------------------------------

def pray_info(pray, path):
    if not pray or not os.path.exists(pray):
        return None
    r = subprocess.run([pray, "info", path], capture_output=True, text=True)
    if r.returncode != 0:
        log("pray info %s failed: %s" % (path, (r.stderr or r.stdout).strip()))
        return None
    return json.loads(r.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n", 1)[1])
    ap.add_argument("families", nargs="*", help="families to make (default: all)")
    ap.add_argument("--size", choices=sorted(SIZES), default="small")
    ap.add_argument("--tets", type=int, help="target tetrahedra (overrides --size)")
    ap.add_argument("--cube", type=int, help="cells per axis of the cube family (e.g. 64)")
    ap.add_argument("--split", type=int, choices=(5, 6), default=6,
                    help="tets per hexahedron of the structured families (default 6)")
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "datasets"))
    ap.add_argument("--pray", default=os.path.join(ROOT, "build", "pray"),
                    help="pray binary for the `pray info` check (skipped if missing)")
    ap.add_argument("--force", action="store_true", help="rebuild files that exist")
    ap.add_argument("--list", action="store_true", help="list families and exit")
    a = ap.parse_args()
    if a.list:
        print("\n".join(FAMILIES))
        return 0
    fams = a.families or FAMILIES
    for fam in fams:
        if fam not in FAMILIES:
            print("generate: unknown family '%s' (known: %s)" % (fam, ", ".join(FAMILIES)),
                  file=sys.stderr)
            return 2
    os.makedirs(a.out, exist_ok=True)
    tag = ("t%d" % a.tets) if a.tets else a.size
    summary = []
    for fam in fams:
        target = a.tets or SIZES[a.size]
        if fam in ("bracket", "plate", "knot") and not a.tets and a.size == "large":
            target = CAD_LARGE
        if fam == "cube":
            n = a.cube or cube_counts(target, a.split)
            name = "cube-%d" % n
        else:
            name = "%s-%s" % (fam, tag)
        if a.split == 5 and fam in ("cube", "delta", "post", "torso"):
            name += "-s5"
        path = os.path.join(a.out, name + ".vtk")
        t0 = time.time()
        existed = os.path.exists(path) and not a.force
        if existed:
            log("%s exists (use --force to rebuild)" % path)
        else:
            log("%s: target %d tets ..." % (name, target))
            if fam == "wavelet":
                gen_wavelet(target, a.split, a.seed, path)
            else:
                gen = globals()["gen_" + fam]
                if fam == "cube":
                    pts, tets, f, field, _ = gen(target, a.split, a.seed, n=n)
                elif fam == "knot":
                    pts, tets, f, field, _ = gen(target, a.split, a.seed, a.out)
                else:
                    pts, tets, f, field, _ = gen(target, a.split, a.seed)
                title = "pray dataset %s (datasets/generate.py, seed %d)" % (name, a.seed)
                write_vtk(path, pts, tets, f, field, title)
        info = pray_info(a.pray, path)
        row = {"name": name, "file": os.path.relpath(path, ROOT),
               "seconds": round(time.time() - t0, 1), "bytes": os.path.getsize(path),
               "family": fam, "seed": a.seed, "split": a.split}
        if existed:
            row["seconds"] = None  # not rebuilt: keep the build time recorded before
        if info:
            row.update({k: info.get(k) for k in ("vertices", "tets", "external_faces",
                                                   "bytes_per_tet", "degenerate_tets",
                                                   "reoriented_tets", "non_manifold_faces",
                                                   "scalar_range")})
            if info.get("degenerate_tets") or info.get("non_manifold_faces"):
                log("WARNING: %s has %s degenerate tets, %s non-manifold faces"
                    % (name, info.get("degenerate_tets"), info.get("non_manifold_faces")))
        log("%s: %s" % (name, json.dumps({k: row.get(k) for k in
                                          ("vertices", "tets", "external_faces", "seconds")})))
        summary.append(row)
    # One summary per output folder, merged by name (docs/datasets.md is made from it).
    index = os.path.join(a.out, "datasets.json")
    rows = {}
    if os.path.exists(index):
        try:
            rows = {r["name"]: r for r in json.load(open(index))}
        except (ValueError, KeyError):
            rows = {}
    for r in summary:
        if r.get("seconds") is None and r["name"] in rows:
            r["seconds"] = rows[r["name"]].get("seconds")
        rows[r["name"]] = r
    with open(index, "w") as f:
        json.dump(sorted(rows.values(), key=lambda r: r["name"]), f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
