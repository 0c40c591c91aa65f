/* kernels/shared/lens.h — what a perspective camera changes in a ray's
 * integration.  Instantiated per precision (PRAY_REAL, PRAY_FN); needs
 * nothing.  Owns: the lens record the traversal reads and the map from a
 * screen-space segment to the eye-space segment the integrators take.
 * Must not know about tets, faces or transfer functions.
 *
 * A parallel camera's screen is (x, y) in pixels and z the depth in world
 * units: a segment's length is its z difference and the scalar is linear in
 * screen space, so nothing changes (perspective == 0).
 *
 * A perspective camera (host/view/camera.h) maps a point at eye-space
 * (X, Y, Z), in front of the eye (d = -Z > 0), to
 *   x = ox + f X / d,   y = oy + f Y / d,   w = D / d,
 * f the focal length in pixels, D a depth scale.  In homogeneous
 * coordinates this is linear, (x d, y d, w d, d) = (f X + ox d, f Y + oy d,
 * D, d), so for points with d > 0 planes stay planes and a tetrahedron
 * stays a tetrahedron (its orientation kept: the Jacobian is triangular with
 * diagonal f/d, f/d, D/d^2 > 0), and the ray through the eye and pixel centre
 * (px, py) becomes the line x = px, y = py, travelled towards smaller w
 * (larger w = nearer, as for the parallel depth).  Projection, entry lists
 * and the exit test then run unchanged on (x, y, w).  Two things differ
 * (docs/algorithms.md, "Perspective"):
 *   length: the ray's points are d (u, v, -1) with u = (px - ox) / f,
 *     v = (py - oy) / f, so the eye-space length from w0 to w1 is
 *     D sqrt(1 + u^2 + v^2) (1/w1 - 1/w0) = ray_scale (w0 - w1) / (w0 w1);
 *   scalar: s affine in eye space makes s w affine in (x, y, w) (Heckbert
 *     and Moreton 1991; Blinn's hyperbolic interpolation), so the vertices
 *     carry s w, the traversal interpolates it as it would s, and
 *     s = (s w) / w at each end of the segment.
 * Along the ray, s is affine in eye-space length: the integrators' model of
 * a segment (s linear in t) holds exactly. */

typedef struct PRAY_FN(PrayLens) {
  int perspective;              /* 0: parallel, the screen depth is world length */
  PRAY_REAL origin_x, origin_y; /* where the view axis meets the screen (pixels) */
  PRAY_REAL inv_focal;          /* 1 / f, f the focal length in pixels */
  PRAY_REAL depth_scale;        /* D: the screen depth is w = D / d */
} PRAY_FN(PrayLens);

/* The lens of a traversal's arguments (types.h). */
PRAY_INLINE PRAY_FN(PrayLens) PRAY_FN(pray_params_lens)(const PRAY_FN(PrayTraverseParams) * p) {
  PRAY_FN(PrayLens) lens;
  lens.perspective = p->perspective;
  lens.origin_x = p->lens_origin_x;
  lens.origin_y = p->lens_origin_y;
  lens.inv_focal = p->lens_inv_focal;
  lens.depth_scale = p->lens_depth_scale;
  return lens;
}

/* The eye-space length per unit of (w0 - w1) / (w0 w1) along the ray of
 * pixel centre (px, py): D sqrt(1 + u^2 + v^2). */
PRAY_INLINE PRAY_REAL PRAY_FN(pray_lens_ray_scale)(const PRAY_FN(PrayLens) * lens, PRAY_REAL px,
                                                   PRAY_REAL py) {
  const PRAY_REAL u = (px - lens->origin_x) * lens->inv_focal;
  const PRAY_REAL v = (py - lens->origin_y) * lens->inv_focal;
  return lens->depth_scale * PRAY_SQRT((PRAY_REAL)1 + u * u + v * v);
}

/* A step's screen-space segment, from depth w0 to w1 (w1 <= w0, both > 0),
 * with *len = w0 - w1 and *s0, *s1 the interpolated s w at its ends, into
 * the eye-space length and the scalars. */
PRAY_INLINE void PRAY_FN(pray_lens_segment)(PRAY_REAL ray_scale, PRAY_REAL w0, PRAY_REAL w1,
                                            PRAY_REAL* len, PRAY_REAL* s0, PRAY_REAL* s1) {
  *len = ray_scale * (*len / (w0 * w1));
  *s0 = *s0 / w0;
  *s1 = *s1 / w1;
}
