/* kernels/shared/special.h — the special functions of the integrators:
 * the transmittance e^-x of every segment, and those of the analytic
 * integrator.  Instantiated per precision (PRAY_REAL, PRAY_FN).
 *
 * On a piece of a segment where extinction a and colour c are linear in the
 * distance t (a linear scalar and a linear piece of the transfer function),
 * the emission-absorption integral needs
 *     F(A, B) = int_0^1 exp(-A x - B x^2) dx,  A = a0 l, B = (a1 - a0) l / 2,
 * with A >= 0 and A + 2B >= 0 (both extinctions non-negative).  It is
 *   B > 0:  sqrt(pi / 4B) [erfcx(y0) - e^-(A+B) erfcx(y0 + sqrt B)],  y0 = A / 2 sqrt B
 *   B < 0:  [D(x0) - e^-(A+B) D(x0 - sqrt b)] / sqrt b,  b = -B,  x0 = A / 2 sqrt b
 * with erfcx(y) = exp(y^2) erfc(y) and Dawson's D(x) = exp(-x^2) int_0^x exp(t^2) dt,
 * both written so that nothing overflows; where A and |B| are both small
 * the bracket cancels and a double Taylor series is used instead.
 * Accuracy (tests/unit/integrator_test.cpp against quadrature): relative
 * 2e-6 in float, 1e-12 in double.
 */

/* Terms of the series: more in double. */
#define PRAY_SPECIAL_DOUBLE (sizeof(PRAY_REAL) == 8)

/* e^-x for an optical depth x (>= 0; down to -88 allowed), once per segment.
 * In float one source for both compilers, so that the cpu and OpenCL
 * backends agree bitwise and neither pays for its library's general exp
 * (PoCL's runs a long mul/add chain, glibc's is a call): x = n ln2 + r with
 * |r| <= ln2 / 2 (ln2 split hi + lo, Cody-Waite), e^-r by the degree-7
 * minimax polynomial of Cephes' expf, 1 + z + z^2 P(z) (relative error about
 * 1 ulp; tests/unit/integrator_test.cpp checks <= 2), times 2^-n built in the
 * exponent bits.  Outside [-88, 87] (denormal or overflowing results, NaN)
 * and in double: the library exp. */
/* The float routine for x in [-88, 87] (no range check). */
PRAY_HOT float PRAY_FN(pray_exp_neg_core)(float xf) {
  float n, z, z2, p;
  /* x / ln2 rounded to nearest by the 1.5 * 2^23 shift (no floor(): PoCL's
   * is a dozen instructions with branches) */
  n = PRAY_FMA(xf, 1.44269504088896341f, 12582912.0f) - 12582912.0f;
  z = PRAY_FMA(n, -0.693359375f, xf);  /* ln2_hi: exact product */
  z = -PRAY_FMA(n, 2.12194440e-4f, z); /* ln2 = hi - 2.12e-4 (lo) */
  /* P(z) by Estrin's scheme: half the dependent chain of Horner's */
  z2 = z * z;
  p = PRAY_FMA(PRAY_FMA(1.9875691500e-4f, z, 1.3981999507e-3f), z2 * z2,
               PRAY_FMA(PRAY_FMA(8.3334519073e-3f, z, 4.1665795894e-2f), z2,
                        PRAY_FMA(1.6666665459e-1f, z, 5.0000001201e-1f)));
  p = PRAY_FMA(p, z2, z) + 1.0f;
  return p * PRAY_AS_FLOAT((127 - (int)n) << 23); /* 2^-n, n <= 126 */
}

PRAY_HOT PRAY_REAL PRAY_FN(pray_exp_neg)(PRAY_REAL x) {
  if (PRAY_SPECIAL_DOUBLE) return PRAY_EXP(-x);
  {
    const float xf = (float)x;
    if (!(xf <= 87.0f && xf >= -88.0f)) return PRAY_EXP(-x); /* denormal, overflow, NaN */
    return (PRAY_REAL)PRAY_FN(pray_exp_neg_core)(xf);
  }
}

/* 1 - e^-x for a faint part, 0 <= x < 1/64, in float: the Taylor series
 * x (1 - x (1/2 - x / 6)), whose remainder (below x^4 / 24 < 2.5e-9) is under
 * float's rounding of a transmittance near 1 (6e-8): no exp, no range check.
 * Float only; a double program calls pray_exp_neg (pray_faint_part). */
PRAY_HOT PRAY_REAL PRAY_FN(pray_absorbed_faint)(PRAY_REAL x) {
  return x * ((PRAY_REAL)1 - x * ((PRAY_REAL)0.5 - x * (PRAY_REAL)(1.0 / 6.0)));
}

/* erfcx(y) = exp(y^2) erfc(y) for y >= 0.
 * Float: erfcx(y) = t exp(P(t)), t = 2 / (2 + y), P of degree 11 (the form
 * of Numerical Recipes' erfcc, in which erfc's exp(-y^2) cancels; our own
 * least-squares fit, tools/fit_special.py): one division, one exp and 11
 * FMAs for every y, relative error 4.5e-7.
 * Double: below 2 directly; above, the continued fraction
 * erfc(y) = exp(-y^2) / sqrt(pi) / K(y),
 * K(y) = y + (1/2) / (y + 1 / (y + (3/2) / (y + 2 / (y + ...)))), evaluated
 * bottom-up to a fixed depth (converged to double above y = 2). */
PRAY_INLINE PRAY_REAL PRAY_FN(pray_erfcx)(PRAY_REAL y) {
  if (!PRAY_SPECIAL_DOUBLE) {
    const float t = 2.0f / (2.0f + (float)y);
    float p = -1.7875724774e-01f;
    p = PRAY_FMA(p, t, 9.9135761736e-01f);
    p = PRAY_FMA(p, t, -2.2051075451e+00f);
    p = PRAY_FMA(p, t, 2.3987337858e+00f);
    p = PRAY_FMA(p, t, -1.2254252138e+00f);
    p = PRAY_FMA(p, t, 3.3554024806e-01f);
    p = PRAY_FMA(p, t, -2.3370789692e-01f);
    p = PRAY_FMA(p, t, -7.4734193155e-02f);
    p = PRAY_FMA(p, t, 8.2592433105e-02f);
    p = PRAY_FMA(p, t, 3.7502019901e-01f);
    p = PRAY_FMA(p, t, 9.9999992725e-01f);
    p = PRAY_FMA(p, t, -1.2655121243e+00f);
    return (PRAY_REAL)(t * (float)PRAY_FN(pray_exp_neg)((PRAY_REAL)-p));
  }
  if (y < (PRAY_REAL)2) return PRAY_EXP(y * y) * PRAY_ERFC(y);
  {
    PRAY_REAL t = y;
    int n;
    for (n = 60; n >= 1; --n) t = y + (PRAY_REAL)(0.5 * n) / t;
    return (PRAY_REAL)0.56418958354775628695 / t; /* 1 / sqrt(pi) */
  }
}

/* Dawson's integral D(x) for x >= 0.
 * Float: up to x = 50, D(x) = x N(u) / M(u), u = x^2, a rational function
 * of degrees 7 / 8 (least-squares fit, tools/fit_special.py; relative error
 * 6.5e-7: D ~ x at 0 and ~ 1/(2x) far out, as N / M ~ 1 / (2u)); beyond,
 * the asymptotic series below.
 * Double: a Taylor series near 0, Rybicki's exponentially convergent sum
 * (Numerical Recipes 6.10; step h, error about exp(-(pi / 2h)^2)) in the
 * middle, the asymptotic series far out. */
PRAY_INLINE PRAY_REAL PRAY_FN(pray_dawson)(PRAY_REAL x) {
  if (!PRAY_SPECIAL_DOUBLE && x <= (PRAY_REAL)50) {
    const float xf = (float)x, u = xf * xf;
    float n = 1.0319713923e-06f, m = 2.0639428347e-06f;
    n = PRAY_FMA(n, u, 3.3349958497e-06f);
    n = PRAY_FMA(n, u, 1.0129533510e-04f);
    n = PRAY_FMA(n, u, 7.9529418742e-04f);
    n = PRAY_FMA(n, u, 6.0239563217e-03f);
    n = PRAY_FMA(n, u, 4.2270767980e-02f);
    n = PRAY_FMA(n, u, 8.3568429234e-02f);
    n = PRAY_FMA(n, u, 9.9999993675e-01f);
    m = PRAY_FMA(m, u, 5.6377343523e-06f);
    m = PRAY_FMA(m, u, 1.9831187541e-04f);
    m = PRAY_FMA(m, u, 1.4742850262e-03f);
    m = PRAY_FMA(m, u, 1.1576234449e-02f);
    m = PRAY_FMA(m, u, 6.5925034710e-02f);
    m = PRAY_FMA(m, u, 2.7578465239e-01f);
    m = PRAY_FMA(m, u, 7.5023193196e-01f);
    m = PRAY_FMA(m, u, 1.0f);
    return (PRAY_REAL)(xf * n / m);
  }
  if (x < (PRAY_REAL)0.2) { /* double only from here on, but for x > 50 */
    /* D(x) = sum (-2)^n x^(2n+1) / (2n+1)!! */
    PRAY_REAL x2 = x * x, term = x, sum = x;
    int n;
    for (n = 1; n <= 8; ++n) {
      term *= (PRAY_REAL)-2 * x2 / (PRAY_REAL)(2 * n + 1);
      sum += term;
    }
    return sum;
  }
  if (x > (PRAY_REAL)40) { /* float: x > 50 only */
    /* D(x) ~ 1/(2x) (1 + 1/(2x^2) + 3/(2x^2)^2 + 15/(2x^2)^3 + ...) */
    PRAY_REAL u = (PRAY_REAL)1 / ((PRAY_REAL)2 * x * x), term = 1, sum = 1;
    int n;
    for (n = 1; n <= 6; ++n) {
      term *= (PRAY_REAL)(2 * n - 1) * u;
      sum += term;
    }
    return sum / ((PRAY_REAL)2 * x);
  }
  {
    const PRAY_REAL h = (PRAY_REAL)0.2;
    const int terms = 18;
    /* n0: the even multiple of h nearest x; xp = x - n0 h */
    const PRAY_REAL n0 = (PRAY_REAL)2 * PRAY_FLOOR((PRAY_REAL)0.5 * x / h + (PRAY_REAL)0.5);
    const PRAY_REAL xp = x - n0 * h;
    PRAY_REAL e1 = PRAY_EXP((PRAY_REAL)2 * xp * h), e2 = e1 * e1;
    PRAY_REAL d1 = n0 + (PRAY_REAL)1, d2 = d1 - (PRAY_REAL)2, sum = 0;
    /* c_i = exp(-((2i - 1) h)^2), by the ratio c_{i+1} / c_i = q^i, q = exp(-8 h^2) */
    PRAY_REAL c = PRAY_EXP(-h * h), q = PRAY_EXP((PRAY_REAL)-8 * h * h), r = q;
    int i;
    for (i = 1; i <= terms; ++i) {
      sum += c * (e1 / d1 + (PRAY_REAL)1 / (d2 * e1));
      d1 += (PRAY_REAL)2;
      d2 -= (PRAY_REAL)2;
      e1 *= e2;
      c *= r;
      r *= q;
    }
    return (PRAY_REAL)0.56418958354775628695 * PRAY_EXP(-xp * xp) * sum;
  }
}

/* F(A, B) = int_0^1 exp(-A x - B x^2) dx, A >= 0, A + 2B >= 0. */
PRAY_INLINE PRAY_REAL PRAY_FN(pray_gauss_integral)(PRAY_REAL A, PRAY_REAL B) {
  /* the closed forms lose ~ulp / (A + 2B/A) to cancellation: below `small`
   * the series (error small^(order+1) / (order+1)!) takes over */
  const PRAY_REAL small = PRAY_SPECIAL_DOUBLE ? (PRAY_REAL)0.1 : (PRAY_REAL)0.2;
  if (A + PRAY_FABS(B) < small) {
    /* sum_{j,k} (-A)^j (-B)^k / (j! k! (j + 2k + 1)) up to total order */
    const int order = PRAY_SPECIAL_DOUBLE ? 14 : 7;
    PRAY_REAL sum = 0, bk = 1; /* (-B)^k / k! */
    int j, k;
    for (k = 0; k <= order; ++k) {
      PRAY_REAL aj = 1; /* (-A)^j / j! */
      for (j = 0; j + k <= order; ++j) {
        sum += aj * bk / (PRAY_REAL)(j + 2 * k + 1);
        aj *= -A / (PRAY_REAL)(j + 1);
      }
      bk *= -B / (PRAY_REAL)(k + 1);
    }
    return sum;
  }
  if (B == (PRAY_REAL)0) return -PRAY_EXPM1(-A) / A;
  if (B > (PRAY_REAL)0) {
    const PRAY_REAL sb = PRAY_SQRT(B), y0 = A / ((PRAY_REAL)2 * sb);
    return (PRAY_REAL)0.88622692545275801365 / sb * /* sqrt(pi) / 2 */
           (PRAY_FN(pray_erfcx)(y0) - PRAY_EXP(-(A + B)) * PRAY_FN(pray_erfcx)(y0 + sb));
  }
  {
    const PRAY_REAL sb = PRAY_SQRT(-B), x0 = A / ((PRAY_REAL)2 * sb);
    const PRAY_REAL x1 = PRAY_FMAX(x0 - sb, (PRAY_REAL)0);
    return (PRAY_FN(pray_dawson)(x0) - PRAY_EXP(-(A + B)) * PRAY_FN(pray_dawson)(x1)) / sb;
  }
}
