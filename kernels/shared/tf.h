/* kernels/shared/tf.h — piecewise-linear RGBA transfer function lookup.
 * Instantiated per precision (PRAY_REAL, PRAY_FN).
 *
 * The table is n control points of 5 floats (s, r, g, b, a), s strictly
 * increasing in [0, 1] over the mesh's scalar range, a = extinction per world
 * unit already multiplied by --density.  Outside [s_0, s_{n-1}] the end
 * values hold.  Linear between points (SPEC.md, transfer function file).
 */

typedef struct PRAY_FN(PrayRgba) {
  PRAY_REAL r, g, b, a;
} PRAY_FN(PrayRgba);

/* Index k of the piece [s_k, s_{k+1}] holding s (0 <= k <= n-2); binary search. */
PRAY_INLINE int PRAY_FN(pray_tf_piece)(PRAY_GLOBAL const float* tf, int n, PRAY_REAL s) {
  int lo = 0, hi = n - 1; /* invariant: s_lo <= s < s_hi, or clamped */
  while (hi - lo > 1) {
    int mid = (lo + hi) >> 1;
    if ((PRAY_REAL)tf[5 * mid] <= s)
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

/* The value at s and, in *piece, where s lies: -1 below the first control
 * point, n - 1 at or above the last, else k with s_k <= s < s_{k+1}.  Two
 * scalars with the same piece have no control point strictly between. */
PRAY_INLINE PRAY_FN(PrayRgba)
    PRAY_FN(pray_tf_eval_piece)(PRAY_GLOBAL const float* tf, int n, PRAY_REAL s, int* piece) {
  PRAY_FN(PrayRgba) out;
  PRAY_GLOBAL const float* p;
  if (n == 1 || s <= (PRAY_REAL)tf[0]) {
    p = tf;
    out.r = p[1];
    out.g = p[2];
    out.b = p[3];
    out.a = p[4];
    *piece = n == 1 || s < (PRAY_REAL)tf[0] ? -1 : 0;
    return out;
  }
  if (s >= (PRAY_REAL)tf[5 * (n - 1)]) {
    p = tf + 5 * (n - 1);
    out.r = p[1];
    out.g = p[2];
    out.b = p[3];
    out.a = p[4];
    *piece = n - 1;
    return out;
  }
  {
    const int hint = *piece;
    int k =
        hint >= 0 && hint < n - 1 && (PRAY_REAL)tf[5 * hint] <= s && s < (PRAY_REAL)tf[5 * hint + 5]
            ? hint
            : PRAY_FN(pray_tf_piece)(tf, n, s);
    PRAY_GLOBAL const float* q;
    PRAY_REAL w;
    *piece = k;
    p = tf + 5 * k;
    q = p + 5;
    w = (s - (PRAY_REAL)p[0]) / ((PRAY_REAL)q[0] - (PRAY_REAL)p[0]);
    out.r = (PRAY_REAL)p[1] + w * ((PRAY_REAL)q[1] - (PRAY_REAL)p[1]);
    out.g = (PRAY_REAL)p[2] + w * ((PRAY_REAL)q[2] - (PRAY_REAL)p[2]);
    out.b = (PRAY_REAL)p[3] + w * ((PRAY_REAL)q[3] - (PRAY_REAL)p[3]);
    out.a = (PRAY_REAL)p[4] + w * ((PRAY_REAL)q[4] - (PRAY_REAL)p[4]);
  }
  return out;
}

/* The value at control point j (what pray_tf_eval gives at s = s_j). */
PRAY_INLINE PRAY_FN(PrayRgba) PRAY_FN(pray_tf_point)(PRAY_GLOBAL const float* tf, int j) {
  PRAY_FN(PrayRgba) out;
  out.r = (PRAY_REAL)tf[5 * j + 1];
  out.g = (PRAY_REAL)tf[5 * j + 2];
  out.b = (PRAY_REAL)tf[5 * j + 3];
  out.a = (PRAY_REAL)tf[5 * j + 4];
  return out;
}

PRAY_INLINE PRAY_FN(PrayRgba)
    PRAY_FN(pray_tf_eval)(PRAY_GLOBAL const float* tf, int n, PRAY_REAL s) {
  int piece = -1; /* no hint */
  return PRAY_FN(pray_tf_eval_piece)(tf, n, s, &piece);
}
