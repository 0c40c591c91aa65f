/* kernels/shared/predicates.h — orientation of a ray against a projected edge.
 * Instantiated per precision (PRAY_REAL, PRAY_FN); see math.h.
 *
 * Rays run along -z after rotation, so "does the ray of pixel p cross face
 * (a,b,c)" is the 2D question "is p inside the projected triangle".  Every
 * such test is built from the edge value
 *     orient(a, b, p) = (b - a) x (p - a) = u_a x u_b,   u_v = v - p,
 * (positive when p lies left of a->b).  Two properties make traversal
 * watertight (no ray lost at shared vertices, edges or coplanar faces):
 *   1. the value of an edge is computed from its lower vertex id, so both
 *      tetrahedra sharing the edge see bitwise the same number (negated for
 *      the other direction);
 *   2. the sign is exact for the given relative coordinates (Kahan's FMA
 *      difference of products, relative error <= 2u), and an exact zero is
 *      replaced by the sign of a symbolic perturbation of the ray (simulation
 *      of simplicity, below), returned as a signed zero.
 * Together the signs are those of one consistent planar configuration, in
 * which the exit face of every tetrahedron is unique (traverse.h).
 */

/* u x w = ux*wy - uy*wx, Kahan's algorithm (error <= 2 ulp, sign exact). */
PRAY_HOT PRAY_REAL PRAY_FN(pray_cross2)(PRAY_REAL ux, PRAY_REAL uy, PRAY_REAL wx, PRAY_REAL wy) {
  PRAY_REAL t = uy * wx;
  PRAY_REAL e = PRAY_FMA(uy, wx, -t); /* exact rounding error of t */
  PRAY_REAL f = PRAY_FMA(ux, wy, -t);
  return f - e;
}

/* orient(a, b, p) with p at the origin of the relative coordinates (a, b
 * relative positions, az, bz their depths).  Never a plain zero: ties come
 * back as +0 or -0 by the sign of one consistent perturbation, so that
 * PRAY_SIGNBIT() gives the side for every edge.  The perturbation moves the
 * ray's origin to p' = p + (e, e^2) and tilts its direction by eta << e^2 in
 * x (every vertex projects to x - eta z):
 *   - an edge that projects to a segment: orient(lo, hi, p') =
 *     -e (hy - ly) + e^2 (hx - lx);
 *   - an edge parallel to the view (both ends on one 2D point w, the edges of
 *     faces seen edge-on): only the tilt separates its ends, and
 *     orient(lo, hi, p') = -eta (z_lo - z_hi) w'_y with w'_y = w_y - e^2.
 * Ignoring the second kind (a rule by vertex ids instead) lets a ray lying
 * in the plane of an edge-on boundary face leave the mesh through it half-way
 * (found by the stability suite on post:12 seen down the post).
 * pray_edge_value_untied is the value without the perturbation (a tie comes
 * back as a zero of either sign); pray_edge_value adds it. */
PRAY_HOT PRAY_REAL PRAY_FN(pray_edge_value_untied)(int ia, PRAY_REAL ax, PRAY_REAL ay, int ib,
                                                   PRAY_REAL bx, PRAY_REAL by) {
  int flip = ia > ib;
  PRAY_REAL lx = flip ? bx : ax, ly = flip ? by : ay;
  PRAY_REAL hx = flip ? ax : bx, hy = flip ? ay : by;
  PRAY_REAL v = PRAY_FN(pray_cross2)(lx, ly, hx, hy);
  return flip ? -v : v;
}

/* The perturbed sign of a tie (an edge value exactly zero), as +0 or -0: the
 * rules above, branch-free (selects only, so that it vectorises). */
PRAY_HOT PRAY_REAL PRAY_FN(pray_edge_tie)(int ia, PRAY_REAL ax, PRAY_REAL ay, PRAY_REAL az, int ib,
                                          PRAY_REAL bx, PRAY_REAL by, PRAY_REAL bz) {
  const int flip = ia > ib;
  const PRAY_REAL lx = flip ? bx : ax, ly = flip ? by : ay, lz = flip ? bz : az;
  const PRAY_REAL hx = flip ? ax : bx, hy = flip ? ay : by, hz = flip ? az : bz;
  const PRAY_REAL dy = hy - ly, dx = hx - lx;
  const PRAY_REAL edge_on = (lz > hz) == (ly > (PRAY_REAL)0) ? (PRAY_REAL)-1 : (PRAY_REAL)1;
  const PRAY_REAL on_axis = lz > hz ? (PRAY_REAL)1 : (PRAY_REAL)-1; /* w_y = 0 */
  const PRAY_REAL side = dy != (PRAY_REAL)0
                             ? -dy
                             : (dx != (PRAY_REAL)0 ? dx : (ly != (PRAY_REAL)0 ? edge_on : on_axis));
  const PRAY_REAL v = PRAY_COPYSIGN((PRAY_REAL)0, side);
  return flip ? -v : v;
}

PRAY_HOT PRAY_REAL PRAY_FN(pray_edge_value)(int ia, PRAY_REAL ax, PRAY_REAL ay, PRAY_REAL az,
                                            int ib, PRAY_REAL bx, PRAY_REAL by, PRAY_REAL bz) {
  PRAY_REAL v = PRAY_FN(pray_edge_value_untied)(ia, ax, ay, ib, bx, by);
  if (v == (PRAY_REAL)0) return PRAY_FN(pray_edge_tie)(ia, ax, ay, az, ib, bx, by, bz);
  return v;
}

/* p strictly left of the edge after perturbation. */
PRAY_INLINE int PRAY_FN(pray_is_left)(PRAY_REAL edge_value) {
  return !PRAY_SIGNBIT(edge_value);
}
