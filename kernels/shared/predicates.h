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
 *      replaced by the sign of a symbolic perturbation p' = p + (e, e^2)
 *      (simulation of simplicity), returned as a signed zero.
 * Together the signs are those of one consistent planar configuration, in
 * which the exit face of every tetrahedron is unique (traverse.h).
 */

/* u x w = ux*wy - uy*wx, Kahan's algorithm (error <= 2 ulp, sign exact). */
PRAY_INLINE PRAY_REAL PRAY_FN(pray_cross2)(PRAY_REAL ux, PRAY_REAL uy, PRAY_REAL wx, PRAY_REAL wy) {
  PRAY_REAL t = uy * wx;
  PRAY_REAL e = PRAY_FMA(uy, wx, -t); /* exact rounding error of t */
  PRAY_REAL f = PRAY_FMA(ux, wy, -t);
  return f - e;
}

/* orient(a, b, p) with p at the origin of the relative coordinates.  Never a
 * plain zero: ties come back as +0 or -0 by the perturbation rule, so that
 * PRAY_SIGNBIT() gives the side for every edge. */
PRAY_INLINE PRAY_REAL PRAY_FN(pray_edge_value)(int ia, PRAY_REAL ax, PRAY_REAL ay, int ib,
                                               PRAY_REAL bx, PRAY_REAL by) {
  int flip = ia > ib;
  PRAY_REAL lx = flip ? bx : ax, ly = flip ? by : ay;
  PRAY_REAL hx = flip ? ax : bx, hy = flip ? ay : by;
  PRAY_REAL v = PRAY_FN(pray_cross2)(lx, ly, hx, hy);
  if (v == (PRAY_REAL)0) {
    /* orient(lo, hi, p + (e, e^2)) = -e (hy - ly) + e^2 (hx - lx) */
    PRAY_REAL dy = hy - ly, dx = hx - lx;
    PRAY_REAL side = dy != (PRAY_REAL)0 ? -dy : (dx != (PRAY_REAL)0 ? dx : (PRAY_REAL)1);
    v = PRAY_COPYSIGN((PRAY_REAL)0, side);
  }
  return flip ? -v : v;
}

/* p strictly left of the edge after perturbation. */
PRAY_INLINE int PRAY_FN(pray_is_left)(PRAY_REAL edge_value) {
  return !PRAY_SIGNBIT(edge_value);
}
