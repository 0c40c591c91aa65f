/* kernels/shared/integrate.h — the emission-absorption integral of Max (1995)
 * over one tetrahedron segment.  Instantiated per precision (PRAY_REAL, PRAY_FN);
 * needs tf.h and special.h.
 *
 * Front to back along a ray, with extinction a(s) and colour rgb(s) from the
 * transfer function and the scalar s linear along the segment:
 *   T(t) = exp(-int_0^t a),  C += int rgb a T dt,  alpha = 1 - T(end).
 * The accumulator holds premultiplied C and the transmittance T.
 *
 * Integrators (types.h ids):
 *   constant       the transfer function at the segment's mid-scalar (1 lookup)
 *   linear:k       k equal sub-steps, each constant at its own midpoint
 *   preintegrated  Engel et al. (2001): a table over (s_front, s_back) of the
 *                  mean extinction (exact) and the effective colour of a
 *                  segment of reference length L0; other lengths scale the
 *                  optical depth exactly and keep the colour (exact for a
 *                  constant colour; host/optics/preintegration.h builds it)
 *   exact          the segment cut at the transfer function's control points;
 *                  on each piece a and c are linear in t and the integral is
 *                  closed-form: T = exp(-(a0 + a1) l / 2) and
 *                  C = c0 - c1 T + (c1 - c0) F(a0 l, (a1 - a0) l / 2) (special.h)
 *   auto           per piece between control points, the midpoint rule when
 *                  its error bound times the transmittance fits the pixel's
 *                  budget (pray_within_budget: the bounds of all the pixel's
 *                  pieces, each times the transmittance in front of it,
 *                  sum to at most the tolerance)
 *                  (there the optical depth is exact and only the colour's
 *                  correlation with absorption is missed, see pray_record_piece),
 *                  else the exact colour with the mean transmittance by the
 *                  trapezoid rule with two end corrections (no exp more),
 *                  then by that rule on both halves (one more), when its
 *                  bound meets it (pray_piece_quadrature), else the exact
 *                  form: model no more than the scene needs.  In a crossing
 *                  of control points, a part whose colour varies skips the
 *                  midpoint rule (pray_edge_part: there it costs about what
 *                  the corrected rule costs).  Midpoint and corrected pieces
 *                  count as cheap_pieces, the exact form as exact_pieces.
 */

typedef struct PRAY_FN(PrayAccum) {
  PRAY_REAL r, g, b; /* premultiplied colour so far */
  PRAY_REAL t;       /* transmittance so far */
  /* The piece of the last scalar looked up: the exit of one segment is the
   * entry of the next, so piecewise integrators locate each point once. */
  PRAY_REAL last_s;
  int last_piece; /* pray_tf_piece of last_s (a hint when has_last is 0) */
  int has_last;
  unsigned cheap_pieces, exact_pieces; /* auto: how each piece was integrated */
  /* auto and exact: the pixel's error bound so far, the sum of its pieces'
   * bounds each times the transmittance in front of it (docs/accuracy.md,
   * "The per-pixel tolerance"), and at the opacity cut-off the transmittance
   * left (pray_trace_ray) */
  PRAY_REAL err;
} PRAY_FN(PrayAccum);

/* What the integrators read: the transfer function, the integrator and its
 * parameters, the pre-integration table. */
typedef struct PRAY_FN(PrayOptics) {
  PRAY_GLOBAL const float* tf; /* tf.h layout, density applied */
  int tf_n;
  int integrator; /* PRAY_INTEGRATOR_* */
  int substeps;   /* linear:k */
  /* auto: the integration's share of the pixel's error budget, E minus the
   * cut-off's share (host: FrameContext::integration_budget): a piece may
   * take a cheap rule while the bound spent stays within the budget so far,
   * half of it plus half times the opacity (pray_within_budget) */
  PRAY_REAL tolerance;
  PRAY_GLOBAL const float* table; /* preintegrated: n x n x (r, g, b, mean a) */
  int table_n;
} PRAY_FN(PrayOptics);

/* The integrators' parameters of a traversal's arguments (types.h). */
PRAY_INLINE PRAY_FN(PrayOptics)
    PRAY_FN(pray_params_optics)(const PRAY_FN(PrayTraverseParams) * p, PRAY_GLOBAL const float* tf,
                                PRAY_GLOBAL const float* table) {
  PRAY_FN(PrayOptics) o;
  o.tf = tf;
  o.tf_n = p->tf_n;
  o.integrator = p->integrator;
  o.substeps = p->substeps;
  o.tolerance = p->tolerance;
  o.table = table;
  o.table_n = p->table_n;
  return o;
}

PRAY_INLINE PRAY_FN(PrayAccum) PRAY_FN(pray_accum_init)(void) {
  PRAY_FN(PrayAccum) acc;
  acc.r = 0;
  acc.g = 0;
  acc.b = 0;
  acc.t = 1;
  acc.last_s = 0;
  acc.last_piece = -1;
  acc.has_last = 0;
  acc.cheap_pieces = 0;
  acc.exact_pieces = 0;
  acc.err = 0;
  return acc;
}

/* Constant colour c over a part of transmittance keep (closed form):
 *   C += T c (1 - keep),  T *= keep. */
PRAY_HOT void PRAY_FN(pray_composite_keep)(PRAY_FN(PrayAccum) * PRAY_RESTRICT acc,
                                           PRAY_FN(PrayRgba) c, PRAY_REAL keep) {
  PRAY_REAL w = acc->t * ((PRAY_REAL)1 - keep);
  acc->r += w * c.r;
  acc->g += w * c.g;
  acc->b += w * c.b;
  acc->t *= keep;
}

/* The same with the part's absorption 1 - keep given instead:
 *   C += T c absorbed,  T -= T absorbed. */
PRAY_HOT void PRAY_FN(pray_composite_absorbed)(PRAY_FN(PrayAccum) * PRAY_RESTRICT acc,
                                               PRAY_FN(PrayRgba) c, PRAY_REAL absorbed) {
  PRAY_REAL w = acc->t * absorbed;
  acc->r += w * c.r;
  acc->g += w * c.g;
  acc->b += w * c.b;
  acc->t -= w;
}

/* Constant extinction a and colour c over length len: keep = e^{-a len}. */
PRAY_HOT void PRAY_FN(pray_composite_constant)(PRAY_FN(PrayAccum) * PRAY_RESTRICT acc,
                                               PRAY_FN(PrayRgba) c, PRAY_REAL len) {
  PRAY_FN(pray_composite_keep)(acc, c, PRAY_FN(pray_exp_neg)(c.a * len));
}

/* Piecewise-constant: the transfer function at the segment midpoint. */
PRAY_HOT void PRAY_FN(pray_integrate_constant)(PRAY_FN(PrayAccum) * PRAY_RESTRICT acc,
                                               const PRAY_FN(PrayOptics) * o, PRAY_REAL len,
                                               PRAY_REAL s0, PRAY_REAL s1) {
  PRAY_REAL sm = (PRAY_REAL)0.5 * (s0 + s1);
  PRAY_FN(pray_composite_constant)
  (acc, PRAY_FN(pray_tf_eval_piece)(o->tf, o->tf_n, sm, &acc->last_piece), len);
}

/* k equal sub-steps, each constant at its own midpoint (a Riemann sum on the
 * linearly interpolated scalar; error O(len^2 / k^2) per segment). */
PRAY_OUTLINE void PRAY_FN(pray_integrate_linear)(PRAY_FN(PrayAccum) * PRAY_RESTRICT acc,
                                                 const PRAY_FN(PrayOptics) * o, PRAY_REAL len,
                                                 PRAY_REAL s0, PRAY_REAL s1) {
  int k = o->substeps < 1 ? 1 : o->substeps;
  PRAY_REAL h = len / (PRAY_REAL)k;
  PRAY_REAL ds = (s1 - s0) / (PRAY_REAL)k;
  int i;
  for (i = 0; i < k; ++i) {
    PRAY_REAL sm = s0 + ((PRAY_REAL)i + (PRAY_REAL)0.5) * ds;
    PRAY_FN(pray_composite_constant)
    (acc, PRAY_FN(pray_tf_eval_piece)(o->tf, o->tf_n, sm, &acc->last_piece), h);
  }
}

/* Engel et al. (2001): bilinear lookup of (effective colour, mean
 * extinction) at (s0, s1); optical depth mean_a * len, colour kept. */
PRAY_OUTLINE void PRAY_FN(pray_integrate_preintegrated)(PRAY_FN(PrayAccum) * PRAY_RESTRICT acc,
                                                        const PRAY_FN(PrayOptics) * o,
                                                        PRAY_REAL len, PRAY_REAL s0, PRAY_REAL s1) {
  const int n = o->table_n;
  const PRAY_REAL scale = (PRAY_REAL)(n - 1);
  PRAY_REAL u = PRAY_FMIN(PRAY_FMAX(s0, (PRAY_REAL)0), (PRAY_REAL)1) * scale;
  PRAY_REAL v = PRAY_FMIN(PRAY_FMAX(s1, (PRAY_REAL)0), (PRAY_REAL)1) * scale;
  int i = (int)u, j = (int)v, k; /* u, v >= 0: truncation is floor (PoCL's floor is slow) */
  PRAY_REAL fu, fv, e[4];
  PRAY_GLOBAL const float *p00, *p01, *p10, *p11;
  PRAY_FN(PrayRgba) c;
  if (i > n - 2) i = n - 2;
  if (j > n - 2) j = n - 2;
  fu = u - (PRAY_REAL)i;
  fv = v - (PRAY_REAL)j;
  p00 = o->table + 4 * (i * n + j);
  p01 = p00 + 4;
  p10 = p00 + 4 * n;
  p11 = p10 + 4;
  for (k = 0; k < 4; ++k)
    e[k] =
        ((PRAY_REAL)1 - fu) * (((PRAY_REAL)1 - fv) * (PRAY_REAL)p00[k] + fv * (PRAY_REAL)p01[k]) +
        fu * (((PRAY_REAL)1 - fv) * (PRAY_REAL)p10[k] + fv * (PRAY_REAL)p11[k]);
  c.r = e[0];
  c.g = e[1];
  c.b = e[2];
  c.a = e[3];
  PRAY_FN(pray_composite_constant)(acc, c, len);
}

/* The piece of s, reusing the previous lookup when it was at s. */
PRAY_INLINE int PRAY_FN(pray_piece_cached)(PRAY_FN(PrayAccum) * PRAY_RESTRICT acc,
                                           const PRAY_FN(PrayOptics) * o, PRAY_REAL s) {
  if (!(acc->has_last && acc->last_s == s)) {
    acc->last_piece = PRAY_FN(pray_tf_piece_from)(o->tf, o->tf_n, s, acc->last_piece);
    acc->last_s = s;
    acc->has_last = 1;
  }
  return acc->last_piece;
}

/* Closed form on one linear piece of length l (extinction and colour linear
 * from (c0, a0) to (c1, a1)): the piece's premultiplied colour in r, g, b and
 * its transmittance in a.  By value, so that the accumulator of the hot loop
 * never escapes into this rarely taken, large function. */
PRAY_COLD PRAY_FN(PrayRgba)
    PRAY_FN(pray_piece_exact)(PRAY_FN(PrayRgba) c0, PRAY_FN(PrayRgba) c1, PRAY_REAL l) {
  const PRAY_REAL A = c0.a * l, B = (c1.a - c0.a) * l * (PRAY_REAL)0.5;
  const PRAY_REAL keep = PRAY_FN(pray_exp_neg)(A + B); /* exact: trapezoid optical depth */
  const PRAY_REAL F = PRAY_FN(pray_gauss_integral)(A, B);
  PRAY_FN(PrayRgba) out;
  out.r = c0.r - c1.r * keep + (c1.r - c0.r) * F;
  out.g = c0.g - c1.g * keep + (c1.g - c0.g) * F;
  out.b = c0.b - c1.b * keep + (c1.b - c0.b) * F;
  out.a = keep;
  return out;
}

/* The largest colour change max(|dr|, |dg|, |db|) of a change d. */
PRAY_HOT PRAY_REAL PRAY_FN(pray_colour_span)(const PRAY_FN(PrayRgba) * d) {
  return PRAY_FMAX(PRAY_FABS(d->r), PRAY_FMAX(PRAY_FABS(d->g), PRAY_FABS(d->b)));
}

/* The per-pixel budget (docs/accuracy.md, "The per-pixel tolerance"): a
 * piece that leaves the transmittance at t_new may bring the pixel's bound
 * (spent: its bound so far plus the piece's own times the transmittance in
 * front of it) up to tolerance (1 - t_new / 2): half the budget at once,
 * the other half as the ray's opacity grows.  Then err <= tolerance
 * (1 - T / 2) <= tolerance all along the ray, whatever follows: unspent
 * budget of faint or exact pieces carries on; a thin ray, whose opacity
 * never grows, still has half of it. */
PRAY_HOT int PRAY_FN(pray_within_budget)(const PRAY_FN(PrayOptics) * o, PRAY_REAL spent,
                                         PRAY_REAL t_new) {
  return spent <= o->tolerance * ((PRAY_REAL)1 - (PRAY_REAL)0.5 * t_new);
}

/* The midpoint rule's small-depth moment l (|da| + a^2 l) / 12 of a piece of
 * length l, extinction change |da| and extinction a (see pray_record_piece);
 * times 1/12, not divided by 12: this sits on every segment's critical path. */
PRAY_HOT PRAY_REAL PRAY_FN(pray_midpoint_moment)(PRAY_REAL l, PRAY_REAL da, PRAY_REAL a) {
  return l * (da + a * a * l) * (PRAY_REAL)0.083333333333333333;
}

PRAY_INLINE void PRAY_FN(pray_piece_closed_form)(PRAY_FN(PrayAccum) * PRAY_RESTRICT acc,
                                                 PRAY_FN(PrayRgba) c0, PRAY_FN(PrayRgba) c1,
                                                 PRAY_REAL l) {
  const PRAY_FN(PrayRgba) e = PRAY_FN(pray_piece_exact)(c0, c1, l);
  acc->r += acc->t * e.r;
  acc->g += acc->t * e.g;
  acc->b += acc->t * e.b;
  acc->t *= e.a;
  acc->exact_pieces++;
}

/* auto's rules for the mean transmittance F = int_0^1 T(x) dx of a piece,
 * T(x) = exp(-A x - B x^2), t1 = T(1) = e^-(A+B) (the exact optical depth,
 * from the midpoint lookup).  The extinction in units of 1/l is
 * a(x) = A + 2Bx, and T^(n) = P_n(a, a') T with P_{n+1} = P_n' - a P_n:
 *   P_1 = -a,  P_3 = a (3a' - a^2),
 *   P_6 = a^6 - 15 a^4 a' + 45 a^2 a'^2 - 15 a'^3.
 * The trapezoid rule with the first two Euler-Maclaurin end corrections,
 *   F ~ (1 + t1) / 2 - (T'(1) - T'(0)) / 12 + (T^(3)(1) - T^(3)(0)) / 720,
 * needs only T at the ends; its error is B_6 / 6! T^(6)(xi) = T^(6)(xi) / 30240.
 * This is the two corrections alone, F - (1 + t1) / 2: the colour needs only
 * them (pray_piece_from_mid). */
PRAY_HOT PRAY_REAL PRAY_FN(pray_mean_transmittance_correction)(PRAY_REAL A, PRAY_REAL B,
                                                               PRAY_REAL t1) {
  const PRAY_REAL a1 = A + (PRAY_REAL)2 * B, da = (PRAY_REAL)2 * B; /* a(1), a' */
  const PRAY_REAL p0 = A * ((PRAY_REAL)3 * da - A * A), p1 = a1 * ((PRAY_REAL)3 * da - a1 * a1);
  return (a1 * t1 - A) * (PRAY_REAL)(1.0 / 12.0) + (p1 * t1 - p0) * (PRAY_REAL)(1.0 / 720.0);
}

/* F itself by that rule. */
PRAY_HOT PRAY_REAL PRAY_FN(pray_mean_transmittance_corrected)(PRAY_REAL A, PRAY_REAL B,
                                                              PRAY_REAL t1) {
  return (PRAY_REAL)0.5 * ((PRAY_REAL)1 + t1) +
         PRAY_FN(pray_mean_transmittance_correction)(A, B, t1);
}

/* The corrected rule on each half, one exp more (T(1/2)): on [1/2, 1],
 * T = T(1/2) exp(-(A + B) y / 2 - B y^2 / 4) with y = 2x - 1.  Each half's
 * extinction is half the piece's and its change a quarter, so each P_6 term
 * is 1/64 of the piece's: error T^(6) / (64 * 30240).  (A half that
 * underflows contributes nothing.) */
PRAY_OUTLINE PRAY_REAL PRAY_FN(pray_mean_transmittance_halves)(PRAY_REAL A, PRAY_REAL B,
                                                               PRAY_REAL t1) {
  const PRAY_REAL quarter_b = (PRAY_REAL)0.25 * B;
  const PRAY_REAL t_half = PRAY_FN(pray_exp_neg)((PRAY_REAL)0.5 * A + quarter_b);
  const PRAY_REAL t_rest = t_half > (PRAY_REAL)0 ? t1 / t_half : (PRAY_REAL)0;
  const PRAY_REAL near =
      PRAY_FN(pray_mean_transmittance_corrected)((PRAY_REAL)0.5 * A, quarter_b, t_half);
  const PRAY_REAL far =
      PRAY_FN(pray_mean_transmittance_corrected)((PRAY_REAL)0.5 * (A + B), quarter_b, t_rest);
  return (PRAY_REAL)0.5 * (near + t_half * far);
}

/* The exact colour of a piece from its mid-value m, its change d = c1 - c0
 * over the piece (c = m + d (x - 1/2), x = t / l) and corr = F - (1 + t1) / 2
 * of its mean transmittance F: the closed form's identity
 *   C = c0 (1 - F) + c1 (F - t1) = m (1 - t1) + d corr,
 * which needs neither end value and, with corr computed as such, does not
 * cancel. */
PRAY_HOT void PRAY_FN(pray_piece_from_mid)(PRAY_FN(PrayAccum) * PRAY_RESTRICT acc,
                                           const PRAY_FN(PrayRgba) * m, const PRAY_FN(PrayRgba) * d,
                                           PRAY_REAL corr, PRAY_REAL t1) {
  const PRAY_REAL w = acc->t * ((PRAY_REAL)1 - t1), wd = acc->t * corr;
  acc->r += w * m->r + wd * d->r;
  acc->g += w * m->g + wd * d->g;
  acc->b += w * m->b + wd * d->b;
  acc->t *= t1;
  acc->cheap_pieces++;
}

/* pray_piece_quadrature's rungs past the corrected rule (the rule on halves,
 * the closed form; the rare parts, docs/benchmarks/accuracy/NOTES.md counts them): out
 * of line, so that the corrected rule inlines into the walk without them.  The closed form's end
 * values are m -/+ d / 2, their extinction kept >= 0 against rounding. */
PRAY_OUTLINE void PRAY_FN(pray_piece_thick)(PRAY_FN(PrayAccum) * PRAY_RESTRICT acc,
                                            const PRAY_FN(PrayOptics) * o,
                                            const PRAY_FN(PrayRgba) * m,
                                            const PRAY_FN(PrayRgba) * d, PRAY_REAL l, PRAY_REAL t1,
                                            PRAY_REAL error, PRAY_REAL A, PRAY_REAL B) {
  const PRAY_REAL spent = acc->err + error * (PRAY_REAL)(1.0 / 1935360.0);
  if (PRAY_FN(pray_within_budget)(o, spent, acc->t * t1)) {
    const PRAY_REAL F = PRAY_FN(pray_mean_transmittance_halves)(A, B, t1);
    PRAY_FN(pray_piece_from_mid)(acc, m, d, F - (PRAY_REAL)0.5 * ((PRAY_REAL)1 + t1), t1);
    acc->err = spent;
  } else {
    PRAY_FN(PrayRgba) c0, c1;
    c0.r = PRAY_FMA(d->r, (PRAY_REAL)-0.5, m->r);
    c0.g = PRAY_FMA(d->g, (PRAY_REAL)-0.5, m->g);
    c0.b = PRAY_FMA(d->b, (PRAY_REAL)-0.5, m->b);
    c0.a = PRAY_FMAX(PRAY_FMA(d->a, (PRAY_REAL)-0.5, m->a), (PRAY_REAL)0);
    c1.r = PRAY_FMA(d->r, (PRAY_REAL)0.5, m->r);
    c1.g = PRAY_FMA(d->g, (PRAY_REAL)0.5, m->g);
    c1.b = PRAY_FMA(d->b, (PRAY_REAL)0.5, m->b);
    c1.a = PRAY_FMAX(PRAY_FMA(d->a, (PRAY_REAL)0.5, m->a), (PRAY_REAL)0);
    PRAY_FN(pray_piece_closed_form)(acc, c0, c1, l);
  }
}

/* auto, a piece of length l with mid-value m, change d = c1 - c0 from end to
 * end and transmittance t1.  With c linear in x = t / l the colour is exact
 * given F (pray_piece_from_mid), so only F is approximated.  With alpha the
 * largest extinction of the piece, m.a l + |d.a| l / 2, and beta = |d.a| l its
 * change, both in units of 1/l, T <= 1 bounds the error of C by
 * |dc| T^(6) / 30240 <= |dc| t6 / 30240 with
 *   t6 = alpha^6 + 15 alpha^4 beta + 45 alpha^2 beta^2 + 15 beta^3
 * for the corrected trapezoid rule (no exp) and by |dc| t6 / (64 * 30240)
 * for the rule on halves (one exp); the first whose bound times the
 * transmittance fits the pixel's budget (pray_within_budget) is taken.  Else (an optically thick
 * piece) the closed form with erfcx or Dawson's function.  m and d by
 * address: a 4-float struct by value travels in two registers, stored in
 * halves and reloaded whole, which stalls store forwarding. */
PRAY_HOT void PRAY_FN(pray_piece_quadrature)(PRAY_FN(PrayAccum) * PRAY_RESTRICT acc,
                                             const PRAY_FN(PrayOptics) * o,
                                             const PRAY_FN(PrayRgba) * m,
                                             const PRAY_FN(PrayRgba) * d, PRAY_REAL l,
                                             PRAY_REAL t1) {
  const PRAY_REAL beta = PRAY_FABS(d->a) * l, tau = m->a * l;
  const PRAY_REAL alpha = PRAY_FMA(beta, (PRAY_REAL)0.5, tau);
  const PRAY_REAL a2 = alpha * alpha, b2 = beta * beta;
  const PRAY_REAL t6 =
      a2 * a2 * (a2 + (PRAY_REAL)15 * beta) + b2 * ((PRAY_REAL)45 * a2 + (PRAY_REAL)15 * beta);
  const PRAY_REAL error = acc->t * PRAY_FN(pray_colour_span)(d) * t6;
  const PRAY_REAL B = d->a * l * (PRAY_REAL)0.5, A = tau - B; /* a0 l = tau - B */
  const PRAY_REAL spent = acc->err + error * (PRAY_REAL)(1.0 / 30240.0);
  if (PRAY_FN(pray_within_budget)(o, spent, acc->t * t1)) {
    PRAY_FN(pray_piece_from_mid)
    (acc, m, d, PRAY_FN(pray_mean_transmittance_correction)(A, B, t1), t1);
    acc->err = spent;
  } else {
    PRAY_FN(pray_piece_thick)(acc, o, m, d, l, t1, error, A, B);
  }
}

/* exact and auto: the part [sa, sb] of one transfer-function piece (record
 * rec), of length l along the ray.  There extinction and colour are linear in
 * the distance.  auto takes the midpoint rule when its error bound times the
 * transmittance fits the pixel's budget (pray_within_budget).  The optical depth is exact (a is
 * linear); writing c = c_mid + dc (x - 1/2), the error is dc int (x - 1/2) a T,
 * at most dc / 2 and, for small optical depth, about
 * dc l (|da| + a_mid^2 l) / 12 (pray_midpoint_moment), with dc and da the
 * piece's slopes times |sb - sa|: no lookups at the ends, and the mean of the
 * end values is the value at the mid-scalar.  Else pray_piece_quadrature
 * (auto, with the transmittance of the midpoint lookup: no exp more, and the
 * piece's change from its slopes: no end value) or the closed form (exact),
 * from the end values. */
PRAY_HOT void PRAY_FN(pray_record_piece)(PRAY_FN(PrayAccum) * PRAY_RESTRICT acc,
                                         const PRAY_FN(PrayOptics) * o,
                                         PRAY_GLOBAL const float* rec, PRAY_REAL sa, PRAY_REAL sb,
                                         PRAY_REAL l, int adaptive) {
  if (adaptive) {
    const PRAY_FN(PrayRgba) m = PRAY_FN(pray_tf_record_value)(rec, (PRAY_REAL)0.5 * (sa + sb));
    const PRAY_REAL ds = PRAY_FABS(sb - sa);
    const PRAY_REAL dc = (PRAY_REAL)rec[PRAY_TF_COLOUR_SLOPE] * ds;
    const PRAY_REAL da = PRAY_FABS((PRAY_REAL)rec[PRAY_TF_SLOPE + 3]) * ds;
    const PRAY_REAL moment = PRAY_FN(pray_midpoint_moment)(l, da, m.a);
    const PRAY_REAL keep = PRAY_FN(pray_exp_neg)(m.a * l);
    const PRAY_REAL spent = acc->err + acc->t * dc * PRAY_FMIN((PRAY_REAL)0.5, moment);
    if (PRAY_FN(pray_within_budget)(o, spent, acc->t * keep)) {
      PRAY_FN(pray_composite_keep)(acc, m, keep);
      acc->err = spent;
      acc->cheap_pieces++;
    } else {
      const PRAY_FN(PrayRgba) d = PRAY_FN(pray_tf_record_change)(rec, sb - sa);
      PRAY_FN(pray_piece_quadrature)(acc, o, &m, &d, l, keep);
    }
  } else {
    PRAY_FN(pray_piece_closed_form)
    (acc, PRAY_FN(pray_tf_record_value)(rec, sa), PRAY_FN(pray_tf_record_value)(rec, sb), l);
  }
}

/* auto, the part [sa, sb] of length l of a crossing in a piece whose colour
 * varies (the edges of the features of `bands`): pray_piece_quadrature
 * straight away, without the midpoint rule's bound.  Where both would do,
 * the corrected rule costs ~20 flops more than the midpoint rule, with the
 * same exp and lookup, and on such parts the midpoint bound fails about as
 * often as it holds, so a branch on it is mispredicted (the counts are in
 * docs/benchmarks/accuracy/NOTES.md, "Where auto loses on the bands").  Its error is
 * within the same tolerance; the piece counts are the same (both cheap). */
PRAY_HOT void PRAY_FN(pray_edge_part)(PRAY_FN(PrayAccum) * PRAY_RESTRICT acc,
                                      const PRAY_FN(PrayOptics) * o, PRAY_GLOBAL const float* rec,
                                      PRAY_REAL sa, PRAY_REAL sb, PRAY_REAL l) {
  const PRAY_FN(PrayRgba) m = PRAY_FN(pray_tf_record_value)(rec, (PRAY_REAL)0.5 * (sa + sb));
  const PRAY_FN(PrayRgba) d = PRAY_FN(pray_tf_record_change)(rec, sb - sa);
  PRAY_FN(pray_piece_quadrature)(acc, o, &m, &d, l, PRAY_FN(pray_exp_neg)(m.a * l));
}

/* auto, the part [sa, sb] of length l of a piece of one colour (the record's
 * colour slope 0: the faint background between the features of `bands`):
 * pray_record_piece's midpoint rule, whose
 * bound is 0 here (dc = 0), without computing the bound; a part of optical
 * depth under 1/64 absorbs 1 - e^-tau by its series (pray_absorbed_faint, in
 * float), with no exp.  The image differs from the exp's by float rounding
 * only; the piece counts are the same.  Crossings only: the one-piece path
 * stays pray_record_piece, which the lanes' vector step (lanes.h) restates
 * bitwise. */
PRAY_HOT void PRAY_FN(pray_faint_part)(PRAY_FN(PrayAccum) * PRAY_RESTRICT acc,
                                       PRAY_GLOBAL const float* rec, PRAY_REAL sa, PRAY_REAL sb,
                                       PRAY_REAL l) {
  const PRAY_FN(PrayRgba) m = PRAY_FN(pray_tf_record_value)(rec, (PRAY_REAL)0.5 * (sa + sb));
  const PRAY_REAL tau = m.a * l;
  if (!PRAY_SPECIAL_DOUBLE && tau >= (PRAY_REAL)0 && tau < (PRAY_REAL)0.015625) {
    PRAY_FN(pray_composite_absorbed)(acc, m, PRAY_FN(pray_absorbed_faint)(tau));
  } else {
    PRAY_FN(pray_composite_keep)(acc, m, PRAY_FN(pray_exp_neg)(tau));
  }
  acc->cheap_pieces++;
}

/* exact and auto, a segment from piece k0 (at s0) across the control points
 * to s1: one pray_record_piece per piece, cut at the pieces' ends, walking
 * from k0 towards s1 until the piece that holds s1.  The pieces partition
 * the scalars and the walk enters each on the side of s0, so s1 lies in a
 * piece exactly when it is short of the piece's far edge: one comparison a
 * piece, no search; the walk stops at the end pieces whatever s1 is.  Empty
 * parts (an end on a control point, a piece emptied by rounding) are
 * skipped; auto's parts of one-colour pieces take pray_faint_part.
 * `adaptive` and the direction `up` (s1 > s0) are constants where it is
 * inlined: four copies, so that each comparison of the loop is one
 * comparison, not a select on a coin toss per segment.  Returns the piece
 * of s1. */
PRAY_HOT int PRAY_FN(pray_crossing_walk)(PRAY_FN(PrayAccum) * PRAY_RESTRICT acc,
                                         const PRAY_FN(PrayOptics) * o, PRAY_REAL len, PRAY_REAL s0,
                                         PRAY_REAL s1, int k0, int adaptive, int up) {
  const PRAY_REAL per_s = len / (s1 - s0); /* length per unit scalar */
  const int edge_slot = up ? PRAY_TF_HI : PRAY_TF_LO;
  const int dk = up ? 1 : -1, last_k = up ? o->tf_n - 1 : -1;
  PRAY_GLOBAL const float* rec = PRAY_FN(pray_tf_record)(o->tf, o->tf_n, k0);
  PRAY_REAL s = s0;
  int k = k0;
  for (;;) {
    const PRAY_REAL edge = (PRAY_REAL)rec[edge_slot];
    const int last = (up ? s1 < edge : s1 >= edge) | (k == last_k);
    const PRAY_REAL sb = last ? s1 : edge;
    const int part = up ? sb > s : sb < s;
    if (part) {
      const PRAY_REAL l = (sb - s) * per_s;
      if (!adaptive)
        PRAY_FN(pray_record_piece)(acc, o, rec, s, sb, l, 0);
      else if (rec[PRAY_TF_COLOUR_SLOPE] == 0.0f)
        PRAY_FN(pray_faint_part)(acc, rec, s, sb, l);
      else
        PRAY_FN(pray_edge_part)(acc, o, rec, s, sb, l);
    }
    if (last) return k;
    s = part ? sb : s;
    k += dk;
    rec += dk * PRAY_TF_RECORD;
  }
}

PRAY_OUTLINE int PRAY_FN(pray_integrate_crossing)(PRAY_FN(PrayAccum) * PRAY_RESTRICT acc,
                                                  const PRAY_FN(PrayOptics) * o, PRAY_REAL len,
                                                  PRAY_REAL s0, PRAY_REAL s1, int k0,
                                                  int adaptive) {
  if (s1 > s0)
    return adaptive ? PRAY_FN(pray_crossing_walk)(acc, o, len, s0, s1, k0, 1, 1)
                    : PRAY_FN(pray_crossing_walk)(acc, o, len, s0, s1, k0, 0, 1);
  return adaptive ? PRAY_FN(pray_crossing_walk)(acc, o, len, s0, s1, k0, 1, 0)
                  : PRAY_FN(pray_crossing_walk)(acc, o, len, s0, s1, k0, 0, 0);
}

/* exact and auto: the pieces of [s0, s1] between the transfer function's
 * control points.  The common case, both ends in the piece of s0 (no control
 * point between), stays in the hot loop: one range check, and for auto a
 * lookup at the mid-scalar. */
PRAY_HOT void PRAY_FN(pray_integrate_pieces)(PRAY_FN(PrayAccum) * PRAY_RESTRICT acc,
                                             const PRAY_FN(PrayOptics) * o, PRAY_REAL len,
                                             PRAY_REAL s0, PRAY_REAL s1, int adaptive) {
  int k0;
  PRAY_GLOBAL const float* rec;
  if (!(len > (PRAY_REAL)0)) return;
  k0 = PRAY_FN(pray_piece_cached)(acc, o, s0);
  rec = PRAY_FN(pray_tf_record)(o->tf, o->tf_n, k0);
  acc->last_s = s1;
  if (PRAY_FN(pray_tf_record_holds)(rec, s1)) { /* same piece */
    PRAY_FN(pray_record_piece)(acc, o, rec, s0, s1, len, adaptive);
    return;
  }
  acc->last_piece = PRAY_FN(pray_integrate_crossing)(acc, o, len, s0, s1, k0, adaptive);
}

/* Dispatch on the integrator id.  The branch is uniform across a work-group,
 * so it costs nothing measurable in the kernels. */
PRAY_HOT void PRAY_FN(pray_integrate_segment)(PRAY_FN(PrayAccum) * PRAY_RESTRICT acc,
                                              const PRAY_FN(PrayOptics) * o, PRAY_REAL len,
                                              PRAY_REAL s0, PRAY_REAL s1) {
  switch (o->integrator) {
    case PRAY_INTEGRATOR_LINEAR:
      PRAY_FN(pray_integrate_linear)(acc, o, len, s0, s1);
      break;
    case PRAY_INTEGRATOR_PREINTEGRATED:
      PRAY_FN(pray_integrate_preintegrated)(acc, o, len, s0, s1);
      break;
    case PRAY_INTEGRATOR_EXACT:
      PRAY_FN(pray_integrate_pieces)(acc, o, len, s0, s1, 0);
      break;
    case PRAY_INTEGRATOR_AUTO:
      PRAY_FN(pray_integrate_pieces)(acc, o, len, s0, s1, 1);
      break;
    default:
      PRAY_FN(pray_integrate_constant)(acc, o, len, s0, s1);
      break;
  }
}
