/* kernels/shared/tf.h — piecewise-linear RGBA transfer function lookup.
 * Instantiated per precision (PRAY_REAL, PRAY_FN).
 *
 * The table (host/optics/transfer_function.h, pack_transfer_table; offsets
 * PRAY_TF_* in types.h) is
 *   n control points of 5 floats (s, r, g, b, a), s strictly increasing in
 *   [0, 1] over the mesh's scalar range, a = extinction per world unit
 *   (the transfer function's per opacity unit distance, times --density,
 *   over the unit); then
 *   n + 1 piece records of PRAY_TF_RECORD floats, one per piece k = -1 .. n-1
 *   (record k + 1): the scalars [lo, hi) it covers, its origin s_k (s_0 for
 *   piece -1), the largest colour slope max(|dr|, |dg|, |db|) / ds, the value
 *   at the origin (4), the slope per unit s (4) and the rounding error of that
 *   slope in float (4; read by double programs only).
 * Piece -1 is below s_0, n - 1 at or above s_{n-1}: both hold the end value
 * (slope 0).  Between control points the value is linear (docs/cli.md, transfer
 * function file); a lookup is one range check of the piece last used and 4
 * fused multiply-adds, no division.
 */

typedef struct PRAY_FN(PrayRgba) {
  PRAY_REAL r, g, b, a;
} PRAY_FN(PrayRgba);

/* The record of piece k (-1 <= k <= n - 1). */
PRAY_INLINE PRAY_GLOBAL const float* PRAY_FN(pray_tf_record)(PRAY_GLOBAL const float* tf, int n,
                                                             int k) {
  return tf + 5 * n + PRAY_TF_RECORD * (k + 1);
}

/* Whether s lies in the piece of record rec (false for a NaN s). */
PRAY_INLINE int PRAY_FN(pray_tf_record_holds)(PRAY_GLOBAL const float* rec, PRAY_REAL s) {
  return (PRAY_REAL)rec[PRAY_TF_LO] <= s && s < (PRAY_REAL)rec[PRAY_TF_HI];
}

/* The piece holding s: -1 below the first control point (or for a NaN s),
 * n - 1 at or above the last, else k with s_k <= s < s_{k+1}; binary search.
 * Two scalars with the same piece have no control point strictly between. */
PRAY_INLINE int PRAY_FN(pray_tf_piece)(PRAY_GLOBAL const float* tf, int n, PRAY_REAL s) {
  int lo = 0, hi = n; /* invariant: s_lo <= s < s_hi, with s_n = +infinity */
  if (!(s >= (PRAY_REAL)tf[0])) return -1;
  while (hi - lo > 1) {
    int mid = (lo + hi) >> 1;
    if ((PRAY_REAL)tf[5 * mid] <= s)
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

/* The piece holding s, trying `hint` first (the piece of a nearby scalar). */
PRAY_INLINE int PRAY_FN(pray_tf_piece_from)(PRAY_GLOBAL const float* tf, int n, PRAY_REAL s,
                                            int hint) {
  if (hint >= -1 && hint < n &&
      PRAY_FN(pray_tf_record_holds)(PRAY_FN(pray_tf_record)(tf, n, hint), s))
    return hint;
  return PRAY_FN(pray_tf_piece)(tf, n, s);
}

/* u * slope + base for the piece of record rec, channel by channel.  The
 * slope's low part only in double: in float it is below the rounding. */
PRAY_INLINE PRAY_FN(PrayRgba)
    PRAY_FN(pray_tf_record_line)(PRAY_GLOBAL const float* rec, PRAY_REAL u, PRAY_REAL base_r,
                                 PRAY_REAL base_g, PRAY_REAL base_b, PRAY_REAL base_a) {
  PRAY_GLOBAL const float* d = rec + PRAY_TF_SLOPE;
  PRAY_FN(PrayRgba) out;
  out.r = PRAY_FMA(u, (PRAY_REAL)d[0], base_r);
  out.g = PRAY_FMA(u, (PRAY_REAL)d[1], base_g);
  out.b = PRAY_FMA(u, (PRAY_REAL)d[2], base_b);
  out.a = PRAY_FMA(u, (PRAY_REAL)d[3], base_a);
  if (sizeof(PRAY_REAL) > sizeof(float)) {
    PRAY_GLOBAL const float* e = rec + PRAY_TF_SLOPE_LO;
    out.r = PRAY_FMA(u, (PRAY_REAL)e[0], out.r);
    out.g = PRAY_FMA(u, (PRAY_REAL)e[1], out.g);
    out.b = PRAY_FMA(u, (PRAY_REAL)e[2], out.b);
    out.a = PRAY_FMA(u, (PRAY_REAL)e[3], out.a);
  }
  return out;
}

/* The value at s of the piece of record rec: v + (s - origin) * slope. */
PRAY_INLINE PRAY_FN(PrayRgba)
    PRAY_FN(pray_tf_record_value)(PRAY_GLOBAL const float* rec, PRAY_REAL s) {
  PRAY_GLOBAL const float* v = rec + PRAY_TF_VALUE;
  return PRAY_FN(pray_tf_record_line)(rec, s - (PRAY_REAL)rec[PRAY_TF_ORIGIN], (PRAY_REAL)v[0],
                                      (PRAY_REAL)v[1], (PRAY_REAL)v[2], (PRAY_REAL)v[3]);
}

/* The change of the value of the piece of record rec over a scalar change u:
 * u * slope (an FMA onto 0 is the product, rounded once). */
PRAY_INLINE PRAY_FN(PrayRgba)
    PRAY_FN(pray_tf_record_change)(PRAY_GLOBAL const float* rec, PRAY_REAL u) {
  return PRAY_FN(pray_tf_record_line)(rec, u, (PRAY_REAL)0, (PRAY_REAL)0, (PRAY_REAL)0,
                                      (PRAY_REAL)0);
}

/* The value at s; *piece: in, a hint (any int); out, the piece of s. */
PRAY_INLINE PRAY_FN(PrayRgba)
    PRAY_FN(pray_tf_eval_piece)(PRAY_GLOBAL const float* tf, int n, PRAY_REAL s, int* piece) {
  const int k = PRAY_FN(pray_tf_piece_from)(tf, n, s, *piece);
  *piece = k;
  return PRAY_FN(pray_tf_record_value)(PRAY_FN(pray_tf_record)(tf, n, k), s);
}

PRAY_INLINE PRAY_FN(PrayRgba)
    PRAY_FN(pray_tf_eval)(PRAY_GLOBAL const float* tf, int n, PRAY_REAL s) {
  int piece = -2; /* no hint */
  return PRAY_FN(pray_tf_eval_piece)(tf, n, s, &piece);
}
