/* kernels/shared/integrate.h — the emission-absorption integral of Max (1995)
 * over one tetrahedron segment.  Instantiated per precision (PRAY_REAL, PRAY_FN).
 *
 * Front to back along a ray, with extinction a(s) and colour rgb(s) from the
 * transfer function (tf.h) and the scalar s linear along the segment:
 *   T(t) = exp(-int_0^t a),  C += int rgb a T dt,  alpha = 1 - T(end).
 * The accumulator holds premultiplied C and the transmittance T.
 */

typedef struct PRAY_FN(PrayAccum) {
  PRAY_REAL r, g, b; /* premultiplied colour so far */
  PRAY_REAL t;       /* transmittance so far */
} PRAY_FN(PrayAccum);

PRAY_INLINE PRAY_FN(PrayAccum) PRAY_FN(pray_accum_init)(void) {
  PRAY_FN(PrayAccum) acc;
  acc.r = 0;
  acc.g = 0;
  acc.b = 0;
  acc.t = 1;
  return acc;
}

/* Constant extinction a and colour c over length len (closed form):
 *   C += T c (1 - e^{-a len}),  T *= e^{-a len}. */
PRAY_INLINE void PRAY_FN(pray_composite_constant)(PRAY_FN(PrayAccum) * acc, PRAY_FN(PrayRgba) c,
                                                  PRAY_REAL len) {
  PRAY_REAL tau = c.a * len;
  PRAY_REAL keep = PRAY_EXP(-tau);
  PRAY_REAL w = acc->t * ((PRAY_REAL)1 - keep);
  acc->r += w * c.r;
  acc->g += w * c.g;
  acc->b += w * c.b;
  acc->t *= keep;
}

/* Piecewise-constant: the transfer function at the segment midpoint. */
PRAY_INLINE void PRAY_FN(pray_integrate_constant)(PRAY_FN(PrayAccum) * acc,
                                                  PRAY_GLOBAL const float* tf, int tf_n,
                                                  PRAY_REAL len, PRAY_REAL s0, PRAY_REAL s1) {
  PRAY_REAL sm = (PRAY_REAL)0.5 * (s0 + s1);
  PRAY_FN(pray_composite_constant)(acc, PRAY_FN(pray_tf_eval)(tf, tf_n, sm), len);
}

/* k equal sub-steps, each constant at its own midpoint (a Riemann sum on the
 * linearly interpolated scalar; error O(len^2 / k^2) per segment). */
PRAY_INLINE void PRAY_FN(pray_integrate_linear)(PRAY_FN(PrayAccum) * acc,
                                                PRAY_GLOBAL const float* tf, int tf_n,
                                                PRAY_REAL len, PRAY_REAL s0, PRAY_REAL s1,
                                                int substeps) {
  int k = substeps < 1 ? 1 : substeps;
  PRAY_REAL h = len / (PRAY_REAL)k;
  PRAY_REAL ds = (s1 - s0) / (PRAY_REAL)k;
  int i;
  for (i = 0; i < k; ++i) {
    PRAY_REAL sm = s0 + ((PRAY_REAL)i + (PRAY_REAL)0.5) * ds;
    PRAY_FN(pray_composite_constant)(acc, PRAY_FN(pray_tf_eval)(tf, tf_n, sm), h);
  }
}

/* Dispatch on the integrator id (types.h).  The branch is uniform across a
 * work-group, so it costs nothing measurable in the kernels. */
PRAY_INLINE void PRAY_FN(pray_integrate_segment)(PRAY_FN(PrayAccum) * acc,
                                                 PRAY_GLOBAL const float* tf, int tf_n,
                                                 int integrator, int substeps, PRAY_REAL len,
                                                 PRAY_REAL s0, PRAY_REAL s1) {
  if (integrator == PRAY_INTEGRATOR_LINEAR)
    PRAY_FN(pray_integrate_linear)(acc, tf, tf_n, len, s0, s1, substeps);
  else
    PRAY_FN(pray_integrate_constant)(acc, tf, tf_n, len, s0, s1);
}
