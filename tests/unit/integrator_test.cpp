// The integrators: closed forms on constant and linear segments, the
// reference's splits, the analytic integrator's special functions and every
// integrator against the reference quadrature on random segments
// (kernels/shared/special.h, integrate.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <type_traits>

#include "optics/preintegration.h"
#include "optics/transfer_function.h"
#include "render/reference/reference_integrator.h"
#include "util/kernel_math.h"

namespace pray {
namespace {

std::vector<float> flat_tf(float r, float g, float b, float a) {
  return pack_transfer_table({0, r, g, b, a, 1, r, g, b, a});
}

km::PrayOptics_d optics(const std::vector<float>& tf, int kind, int substeps = 4) {
  km::PrayOptics_d o{};
  o.tf = tf.data();
  o.tf_n = transfer_table_points(tf);
  o.integrator = kind;
  o.substeps = substeps;
  o.tolerance = 1e-3;
  return o;
}

TEST(Integrator, ConstantCoefficientsAreExactForEveryIntegrator) {
  const auto tf = flat_tf(0.2f, 0.5f, 1.0f, 3.0f);
  const double len = 0.4, t_expected = std::exp(-3.0 * 0.4);
  for (int kind : {PRAY_INTEGRATOR_CONSTANT, PRAY_INTEGRATOR_LINEAR, PRAY_INTEGRATOR_EXACT,
                   PRAY_INTEGRATOR_AUTO}) {
    km::PrayAccum_d acc = km::pray_accum_init_d();
    const auto o = optics(tf, kind, 5);
    km::pray_integrate_segment_d(&acc, &o, len, 0.1, 0.9);
    EXPECT_NEAR(acc.t, t_expected, 1e-14);
    EXPECT_NEAR(acc.g, 0.5 * (1 - t_expected), 1e-14);
  }
  std::array<double, 3> rgb{0, 0, 0};
  double t = 1;
  ReferenceIntegrator{tf.data(), 2}.segment(len, 0.1, 0.9, rgb, t);
  EXPECT_NEAR(t, t_expected, 1e-14);
  EXPECT_NEAR(rgb[2], 1.0 * (1 - t_expected), 1e-12);
}

TEST(Integrator, LinearScalarInOneTetMatchesClosedForms) {
  // Extinction linear in s, colour constant: T = exp(-(a0 + a1) L / 2) and
  // C = c (1 - T) exactly, for any a(s).
  const std::vector<float> tf = pack_transfer_table({0, 1, 1, 1, 0.5f, 1, 1, 1, 1, 4.5f});
  const double len = 0.8, s0 = 0.2, s1 = 0.7;
  const double a0 = 0.5 + 4 * s0, a1 = 0.5 + 4 * s1;
  const double t_exact = std::exp(-(a0 + a1) * len / 2);
  std::array<double, 3> rgb{0, 0, 0};
  double t = 1;
  ReferenceIntegrator{tf.data(), 2}.segment(len, s0, s1, rgb, t);
  EXPECT_NEAR(t, t_exact, 1e-13);
  EXPECT_NEAR(rgb[0], 1 - t_exact, 1e-12);
  // The midpoint rule is exact for the optical depth of a linear extinction.
  km::PrayAccum_d acc = km::pray_accum_init_d();
  const auto oc = optics(tf, PRAY_INTEGRATOR_CONSTANT);
  km::pray_integrate_segment_d(&acc, &oc, len, s0, s1);
  EXPECT_NEAR(acc.t, t_exact, 1e-14);
  // The analytic integrator: both closed forms.
  km::PrayAccum_d ex = km::pray_accum_init_d();
  const auto oe = optics(tf, PRAY_INTEGRATOR_EXACT);
  km::pray_integrate_segment_d(&ex, &oe, len, s0, s1);
  EXPECT_NEAR(ex.t, t_exact, 1e-14);
  EXPECT_NEAR(ex.r, 1 - t_exact, 1e-13);

  // Colour linear, extinction constant a: C = c0 - c1 T + (c1 - c0)(1 - T)/(a L).
  const std::vector<float> tf2 = pack_transfer_table({0, 0, 0, 0, 2, 1, 1, 0, 0, 2});
  rgb = {0, 0, 0};
  t = 1;
  ReferenceIntegrator{tf2.data(), 2}.segment(len, 0.0, 1.0, rgb, t);
  const double T = std::exp(-2 * len);
  const double c_exact = 0 - 1 * T + (1 - 0) * (1 - T) / (2 * len);
  EXPECT_NEAR(rgb[0], c_exact, 1e-12);
  // Sub-stepping converges to it (second order).
  double prev_err = 1;
  for (int k : {1, 4, 16}) {
    km::PrayAccum_d a = km::pray_accum_init_d();
    const auto ol = optics(tf2, PRAY_INTEGRATOR_LINEAR, k);
    km::pray_integrate_segment_d(&a, &ol, len, 0.0, 1.0);
    const double err = std::fabs(a.r - c_exact);
    EXPECT_LT(err, prev_err / (k == 1 ? 1 : 10));
    prev_err = err;
  }
  km::PrayAccum_d ex2 = km::pray_accum_init_d();
  const auto oe2 = optics(tf2, PRAY_INTEGRATOR_EXACT);
  km::pray_integrate_segment_d(&ex2, &oe2, len, 0.0, 1.0);
  EXPECT_NEAR(ex2.r, c_exact, 1e-13);
}

TEST(Integrator, ReferenceSplitsAtTransferFunctionKinks) {
  // A spike in extinction between two control points inside the segment:
  // the reference must see it, the midpoint rule cannot.
  const std::vector<float> tf = pack_transfer_table(
      {0, 1, 1, 1, 0, 0.45f, 1, 1, 1, 0, 0.5f, 1, 1, 1, 50, 0.55f, 1, 1, 1, 0, 1, 1, 1, 1, 0});
  std::array<double, 3> rgb{0, 0, 0};
  double t = 1;
  ReferenceIntegrator{tf.data(), 5}.segment(1.0, 0.0, 1.0, rgb, t);
  // Optical depth of the triangle: 50 * width / 2 (width = 0.1 up to float).
  EXPECT_NEAR(t, std::exp(-50.0 * (double(0.55f) - double(0.45f)) / 2), 1e-13);
}

// F(A, B) by brute force: composite Simpson with many panels (smooth integrand).
double gauss_integral_quadrature(double A, double B) {
  const int n = 20000;
  double sum = 0;
  for (int i = 0; i <= n; ++i) {
    const double x = double(i) / n;
    const double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    sum += w * std::exp(-A * x - B * x * x);
  }
  return sum / (3.0 * n);
}

TEST(Special, ErfcxAndDawsonMatchTheirDefinitions) {
  for (double y = 0; y < 30; y += 0.173) {
    const long double yl = y;
    const double want = double(std::exp(yl * yl) * std::erfc(yl));  // long double: no overflow
    EXPECT_NEAR(km::pray_erfcx_d(y), want, 1e-13 * want) << y;
    EXPECT_NEAR(km::pray_erfcx_f(float(y)), want, 1e-6 * want) << y;
  }
  // Dawson: D' = 1 - 2 x D, D(0) = 0, checked by the ODE with a central difference
  for (double x = 0.05; x < 60; x *= 1.13) {
    const double h = 1e-5 * std::max(1.0, x);
    const double d = km::pray_dawson_d(x);
    const double deriv = (km::pray_dawson_d(x + h) - km::pray_dawson_d(x - h)) / (2 * h);
    EXPECT_NEAR(deriv, 1 - 2 * x * d, 1e-7 * std::max(1.0, std::fabs(deriv))) << x;
    EXPECT_NEAR(km::pray_dawson_f(float(x)), d, 1e-6 * d) << x;
  }
  EXPECT_NEAR(km::pray_dawson_d(0.9241388730), 0.5410442246, 1e-9);  // the maximum of D
}

TEST(Special, GaussIntegralInEveryRegime) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0, 1);
  int cases = 0;
  for (int i = 0; i < 4000; ++i) {
    // log-uniform magnitudes over 1e-6 .. 60, B of either sign with A + 2B >= 0
    const double A = std::pow(10.0, -6 + 7.8 * u(rng)) * (i % 7 == 0 ? 0 : 1);
    double B = std::pow(10.0, -6 + 7.8 * u(rng)) * (u(rng) < 0.5 ? -1 : 1);
    if (A + 2 * B < 0) B = -A / 2 * u(rng);
    if (A + std::fabs(B) > 80) continue;
    const double want = gauss_integral_quadrature(A, B);
    ASSERT_NEAR(km::pray_gauss_integral_d(A, B), want, 1e-11 * want + 1e-15) << A << " " << B;
    ASSERT_NEAR(km::pray_gauss_integral_f(float(A), float(B)), want, 3e-6 * want + 1e-12)
        << A << " " << B;
    ++cases;
  }
  EXPECT_GT(cases, 3000);
}

// The float transmittance e^-x (special.h) against the double library exp:
// within 2 ulp of the correctly rounded value over the whole range of
// optical depths, exactly 1 at 0, and the library's own value outside.
TEST(Integrator, FloatTransmittanceWithinTwoUlp) {
  int cases = 0;
  for (double x = 0; x < 87; x = x * 1.001 + 1e-7) {
    const float xf = float(x);
    const double want = std::exp(-double(xf));
    const float got = km::pray_exp_neg_f(xf);
    const float rounded = float(want);
    const float ulp = std::nextafter(rounded, 1.0f) - rounded;
    ASSERT_LE(std::fabs(double(got) - want), 2.0 * double(ulp)) << "x = " << xf;
    ++cases;
  }
  EXPECT_GT(cases, 10000);
  EXPECT_EQ(km::pray_exp_neg_f(0.0f), 1.0f);
  EXPECT_EQ(km::pray_exp_neg_f(100.0f), std::exp(-100.0f));
  EXPECT_TRUE(std::isnan(km::pray_exp_neg_f(std::nanf(""))));
  EXPECT_EQ(km::pray_exp_neg_d(0.5), std::exp(-0.5));
}

// The faint parts' absorption (pray_absorbed_faint) against 1 - e^-x: its
// series' remainder and float's rounding, far below a transmittance's ulp.
TEST(Special, FaintAbsorptionIsOneMinusExpBelowFloatRounding) {
  int cases = 0;
  for (double x = 0; x < 0.015625; x = x * 1.01 + 1e-9) {
    const float xf = float(x);
    const double want = -std::expm1(-double(xf));
    const double got = km::pray_absorbed_faint_f(xf);
    ASSERT_LE(std::fabs(got - want), 3e-7 * want + 1e-12) << "x = " << xf;  // ~2.5 ulp of it
    ASSERT_LE(std::fabs(got - want), 4e-9) << "x = " << xf;  // under 6e-8, an ulp of T near 1
    ++cases;
  }
  EXPECT_GT(cases, 1000);
  EXPECT_EQ(km::pray_absorbed_faint_f(0.0f), 0.0f);
}

// auto's walk over a crossing takes pray_faint_part for the parts in pieces of
// one colour, the same result as pray_record_piece's midpoint rule on them (to
// float rounding), and pray_edge_part for the others; the piece counts are
// those of the parts.  The parts are cut here as the walk cuts them.  Against
// the closed form (exact) the walk is within the tolerance on every part.
TEST(Integrator, AutoCrossingPartsTakeTheirRules) {
  const auto loaded = load_transfer_function("bands");
  const auto tf = loaded.packed(1.0);
  const int n = loaded.size();
  km::PrayOptics_f o{};
  o.tf = tf.data();
  o.tf_n = n;
  o.integrator = PRAY_INTEGRATOR_AUTO;
  o.tolerance = 1e-3f;
  km::PrayOptics_f exact = o;
  exact.integrator = PRAY_INTEGRATOR_EXACT;
  std::mt19937 rng(29);
  std::uniform_real_distribution<float> u(0, 1);
  int crossings = 0, faint = 0, edge = 0;
  for (int i = 0; i < 20000; ++i) {
    const float s0 = u(rng), s1 = s0 + 0.08f * (u(rng) - 0.5f), len = 0.1f * u(rng);
    const int k0 = km::pray_tf_piece_f(tf.data(), n, s0),
              k1 = km::pray_tf_piece_f(tf.data(), n, s1);
    if (k0 == k1 || !(len > 0)) continue;
    ++crossings;
    km::PrayAccum_f walked = km::pray_accum_init_f(), parts = km::pray_accum_init_f(),
                    closed = km::pray_accum_init_f();
    walked.t = parts.t = closed.t = 0.3f + 0.7f * u(rng);
    km::pray_integrate_segment_f(&walked, &o, len, s0, s1);
    km::pray_integrate_segment_f(&closed, &exact, len, s0, s1);
    const int dk = s1 > s0 ? 1 : -1;
    float s = s0;
    int cut = 0;
    for (int k = k0;; k += dk) {
      const float* rec = km::pray_tf_record_f(tf.data(), n, k);
      const float sb = k == k1 ? s1 : rec[dk > 0 ? PRAY_TF_HI : PRAY_TF_LO];
      if (sb != s) {
        const float l = (sb - s) * (len / (s1 - s0));
        ++cut;
        if (rec[PRAY_TF_COLOUR_SLOPE] == 0.0f) {
          km::pray_record_piece_f(&parts, &o, rec, s, sb, l, 1);
          ++faint;
        } else {
          km::pray_edge_part_f(&parts, &o, rec, s, sb, l);
          ++edge;
        }
      }
      s = sb;
      if (k == k1) break;
    }
    ASSERT_NEAR(walked.r, parts.r, 4e-7f) << i;
    ASSERT_NEAR(walked.g, parts.g, 4e-7f) << i;
    ASSERT_NEAR(walked.b, parts.b, 4e-7f) << i;
    ASSERT_NEAR(walked.t, parts.t, 4e-7f) << i;
    ASSERT_EQ(walked.cheap_pieces, parts.cheap_pieces) << i;
    ASSERT_EQ(walked.exact_pieces, parts.exact_pieces) << i;
    const float allowed = float(cut) * o.tolerance + 2e-6f;  // float's rounding of the closed form
    ASSERT_NEAR(walked.r, closed.r, allowed) << i;
    ASSERT_NEAR(walked.g, closed.g, allowed) << i;
    ASSERT_NEAR(walked.b, closed.b, allowed) << i;
    // the optical depth is exact: float's rounding of a depth up to ~30
    ASSERT_NEAR(walked.t, closed.t, 1e-6f + 1e-5f * closed.t) << i;
  }
  EXPECT_GT(crossings, 1000);
  EXPECT_GT(faint, 1000);
  EXPECT_GT(edge, 1000);
}

// Random segments through the bands transfer function (thin, opaque bands:
// many control points inside a segment) against the reference quadrature.
TEST(Integrator, EveryIntegratorAgainstTheReference) {
  for (const char* name : {"rainbow", "bands"}) {
    const auto loaded = load_transfer_function(name);
    const auto tf = loaded.packed(2.0);
    const int n = loaded.size();
    const auto table = build_preintegration_table(tf, 128, 0.05);
    std::mt19937 rng(13);
    std::uniform_real_distribution<double> u(0, 1);
    double worst[5] = {0, 0, 0, 0, 0};
    for (int i = 0; i < 3000; ++i) {
      const double len = 0.2 * u(rng), s0 = u(rng), s1 = u(rng);
      std::array<double, 3> rgb{0, 0, 0};
      double t = 1;
      ReferenceIntegrator{tf.data(), n}.segment(len, s0, s1, rgb, t);
      for (int kind = 0; kind <= PRAY_INTEGRATOR_AUTO; ++kind) {
        km::PrayOptics_d o{};
        o.tf = tf.data();
        o.tf_n = n;
        o.integrator = kind;
        o.substeps = 4;
        o.tolerance = 1e-4;
        o.table = table.data();
        o.table_n = 128;
        km::PrayAccum_d acc = km::pray_accum_init_d();
        km::pray_integrate_segment_d(&acc, &o, len, s0, s1);
        const double err = std::max({std::fabs(acc.r - rgb[0]), std::fabs(acc.g - rgb[1]),
                                     std::fabs(acc.b - rgb[2]), std::fabs(acc.t - t)});
        worst[kind] = std::max(worst[kind], err);
        if (kind == PRAY_INTEGRATOR_EXACT) {
          ASSERT_LT(err, 1e-10) << name << " segment " << i;
        }
        if (kind == PRAY_INTEGRATOR_AUTO) {
          ASSERT_LT(err, 2e-4) << name << " segment " << i;
        }
      }
    }
    // The cheap ones are worse on the bands (that is the point of them).
    if (std::string(name) == "bands") {
      EXPECT_GT(worst[PRAY_INTEGRATOR_CONSTANT], 1e-2);
    }
  }
}

TEST(Integrator, AutoModelsNoMoreThanTheSceneNeeds) {
  // A transfer function linear over the whole range: the midpoint rule is
  // within tolerance on short segments, and auto never calls the exact form.
  const std::vector<float> tf = pack_transfer_table({0, 0, 0, 1, 0.5f, 1, 1, 0, 0, 1.5f});
  km::PrayOptics_d o{};
  o.tf = tf.data();
  o.tf_n = 2;
  o.integrator = PRAY_INTEGRATOR_AUTO;
  o.tolerance = 1e-3;
  km::PrayAccum_d acc = km::pray_accum_init_d();
  for (int i = 0; i < 100; ++i)
    km::pray_integrate_segment_d(&acc, &o, 0.01, i / 100.0, (i + 1) / 100.0);
  EXPECT_EQ(acc.exact_pieces, 0u);
  EXPECT_EQ(acc.cheap_pieces, 100u);
  // A tolerance nothing meets: all exact (no sub-steps either).
  o.tolerance = 0;
  acc = km::pray_accum_init_d();
  for (int i = 0; i < 10; ++i)
    km::pray_integrate_segment_d(&acc, &o, 0.01, i / 10.0, (i + 1) / 10.0);
  EXPECT_EQ(acc.exact_pieces, 10u);
}

// Where one midpoint step misses the tolerance, auto takes the corrected
// trapezoid rule (no exp more), then that rule on both halves (one more),
// each where its bound fits the budget, and the closed form beyond.
// Colour ramp 0 -> 1 over the piece (dc = 1) and transmittance 1 in front,
// so the colour is F - t1 and each rung's error is its error of F; the
// budget of a lone piece is the tolerance times 1 - t1 / 2
// (pray_within_budget).
TEST(Integrator, AutoTakesTheCheapRungsBeforeTheClosedForm) {
  km::PrayOptics_d o{};
  o.tf_n = 2;
  o.tolerance = 1e-3;
  const auto run = [&](const std::vector<float>& tf, int kind, double len) {
    o.tf = tf.data();
    o.integrator = kind;
    km::PrayAccum_d acc = km::pray_accum_init_d();
    km::pray_integrate_segment_d(&acc, &o, len, 0.0, 1.0);
    return acc;
  };
  // constant extinction 2: at l = 0.1 (alpha 0.2, beta 0, t1 0.82) the
  // midpoint bound l^2 / 3 = 3.3e-3 misses the budget 5.9e-4, the corrected
  // rule's 0.2^6 / 30240 = 2.1e-9 meets it
  const std::vector<float> flat = pack_transfer_table({0, 0, 0, 0, 2, 1, 1, 1, 1, 2});
  const auto corrected = run(flat, PRAY_INTEGRATOR_AUTO, 0.1);
  const auto exact = run(flat, PRAY_INTEGRATOR_EXACT, 0.1);
  EXPECT_GT(std::fabs(run(flat, PRAY_INTEGRATOR_CONSTANT, 0.1).r - exact.r), o.tolerance);
  EXPECT_EQ(corrected.cheap_pieces, 1u);
  EXPECT_EQ(corrected.exact_pieces, 0u);
  EXPECT_LT(std::fabs(corrected.r - exact.r), 2.2e-9);
  EXPECT_NEAR(corrected.t, exact.t, 1e-15);  // optical depth exact anyway
  // extinction 0 -> 20, l = 0.1 (alpha = beta = 2, t6 = 1384, t1 0.37): the
  // corrected bound 1384 / 30240 = 0.046 misses the budget 8.2e-4, the
  // halves' 1384 / 1935360 = 7.2e-4 meets it
  const std::vector<float> steep = pack_transfer_table({0, 0, 0, 0, 0, 1, 1, 1, 1, 20});
  const auto halves = run(steep, PRAY_INTEGRATOR_AUTO, 0.1);
  o.tolerance = 8e-4;
  EXPECT_EQ(run(steep, PRAY_INTEGRATOR_AUTO, 0.1).exact_pieces, 1u);  // budget 6.5e-4: closed
  o.tolerance = 1e-3;
  const double t1 = std::exp(-1.0);  // A = 0, B = 1
  EXPECT_EQ(halves.cheap_pieces, 1u);
  EXPECT_EQ(halves.exact_pieces, 0u);
  EXPECT_NEAR(halves.r, km::pray_mean_transmittance_halves_d(0, 1, t1) - t1, 1e-15);
  EXPECT_GT(std::fabs(km::pray_mean_transmittance_corrected_d(0, 1, t1) -
                      km::pray_mean_transmittance_halves_d(0, 1, t1)),
            1e-5);  // the two rules are told apart
  EXPECT_LT(std::fabs(halves.r - run(steep, PRAY_INTEGRATOR_EXACT, 0.1).r), 7.2e-4);
  // l = 5 on the flat ramp (alpha 10, t6 = 1e6): the halves' 0.52 misses: the closed form
  const auto far = run(flat, PRAY_INTEGRATOR_AUTO, 5.0);
  EXPECT_EQ(far.exact_pieces, 1u);
  EXPECT_EQ(far.cheap_pieces, 0u);
}

// auto's promise, segment by segment: whatever rung it takes, its colour is
// within the tolerance of the closed form (transmittance 1 in front).  Random
// linear pieces, thin to thick, extinction rising or falling along the ray.
TEST(Integrator, AutoMeetsItsToleranceOnEverySegment) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  int midpoint = 0, cases = 0;
  for (int i = 0; i < 20000; ++i) {
    const float a0 = float(std::pow(10.0, -2 + 3 * u(rng))),
                a1 = float(std::pow(10.0, -2 + 3 * u(rng)));
    const std::vector<float> tf =
        pack_transfer_table({0, float(u(rng)), float(u(rng)), float(u(rng)), a0, 1, float(u(rng)),
                             float(u(rng)), float(u(rng)), a1});
    km::PrayOptics_d o{};
    o.tf = tf.data();
    o.tf_n = 2;
    o.tolerance = std::pow(10.0, -4 + 2 * u(rng));
    const double len = std::pow(10.0, -3 + 3 * u(rng));
    const bool down = u(rng) < 0.5;  // scalar falling along the ray: extinction a1 -> a0
    const auto run = [&](int kind) {
      o.integrator = kind;
      km::PrayAccum_d acc = km::pray_accum_init_d();
      km::pray_integrate_segment_d(&acc, &o, len, down ? 1.0 : 0.0, down ? 0.0 : 1.0);
      return acc;
    };
    const km::PrayAccum_d got = run(PRAY_INTEGRATOR_AUTO), want = run(PRAY_INTEGRATOR_EXACT);
    const double err =
        std::max({std::fabs(got.r - want.r), std::fabs(got.g - want.g), std::fabs(got.b - want.b)});
    ASSERT_LE(err, o.tolerance * (1 + 1e-9))
        << "a " << a0 << " -> " << a1 << (down ? " down" : " up") << ", len " << len
        << ", tolerance " << o.tolerance;
    ASSERT_NEAR(got.t, want.t, 1e-12);
    if (got.exact_pieces == 0) ++midpoint;
    ++cases;
  }
  EXPECT_GT(midpoint, cases / 4);  // the cheap rungs are taken, not only the closed form
}

// The rules for the mean transmittance F(A, B) hold their error bounds
// against the closed form on random pieces, thin to thick, either slope:
// t6 / 30240 for the corrected trapezoid rule and t6 / (64 * 30240) for it on
// halves, t6 = alpha^6 + 15 alpha^4 beta + 45 alpha^2 beta^2 + 15 beta^3 with
// alpha and beta the largest extinction and its change in units of 1/l.
TEST(Integrator, MeanTransmittanceRulesWithinTheirBounds) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  double worst_corrected = 0, worst_halves = 0;
  for (int i = 0; i < 20000; ++i) {
    const double a0 = std::pow(10.0, -3 + 4 * u(rng)), a1 = std::pow(10.0, -3 + 4 * u(rng));
    const double l = std::pow(10.0, -3 + 3 * u(rng));
    const double A = a0 * l, B = (a1 - a0) * l * 0.5, t1 = std::exp(-(A + B));
    const double alpha = std::max(a0, a1) * l, beta = std::fabs(a1 - a0) * l;
    const double a2 = alpha * alpha, b2 = beta * beta;
    const double t6 = a2 * a2 * a2 + 15 * a2 * a2 * beta + 45 * a2 * b2 + 15 * b2 * beta;
    const double F = km::pray_gauss_integral_d(A, B);
    const double err_corrected = std::fabs(km::pray_mean_transmittance_corrected_d(A, B, t1) - F);
    const double err_halves = std::fabs(km::pray_mean_transmittance_halves_d(A, B, t1) - F);
    ASSERT_LE(err_corrected, t6 / 30240 + 1e-13) << a0 << " " << a1 << " " << l;
    ASSERT_LE(err_halves, t6 / 1935360 + 1e-13) << a0 << " " << a1 << " " << l;
    if (t6 > 1e-4) worst_corrected = std::max(worst_corrected, err_corrected / (t6 / 30240));
    if (t6 > 1e-2) worst_halves = std::max(worst_halves, err_halves / (t6 / 1935360));
  }
  EXPECT_GT(worst_corrected, 0.05);  // the bounds are not vacuous: some piece comes near
  EXPECT_GT(worst_halves, 0.05);
}

// A piece through pray_piece_quadrature (from its mid-value and change) keeps
// the corrected rule's colour bound, |dc| times its bound of F, against the
// closed form (tolerance unbounded: the first rung is always taken); the
// transmittance is t1.
TEST(Integrator, QuadraturePieceWithinItsBound) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  km::PrayOptics_d o{};
  o.tolerance = 1e30;
  for (int i = 0; i < 20000; ++i) {
    km::PrayRgba_d c0{u(rng), u(rng), u(rng), std::pow(10.0, -3 + 4 * u(rng))};
    km::PrayRgba_d c1{u(rng), u(rng), u(rng), std::pow(10.0, -3 + 4 * u(rng))};
    const double l = std::pow(10.0, -3 + 3 * u(rng));
    const double t1 = std::exp(-0.5 * (c0.a + c1.a) * l);
    const km::PrayRgba_d m{0.5 * (c0.r + c1.r), 0.5 * (c0.g + c1.g), 0.5 * (c0.b + c1.b),
                           0.5 * (c0.a + c1.a)};
    const km::PrayRgba_d d{c1.r - c0.r, c1.g - c0.g, c1.b - c0.b, c1.a - c0.a};
    km::PrayAccum_d acc = km::pray_accum_init_d();
    km::pray_piece_quadrature_d(&acc, &o, &m, &d, l, t1);
    ASSERT_EQ(acc.cheap_pieces, 1u);
    const km::PrayRgba_d e = km::pray_piece_exact_d(c0, c1, l);
    const double alpha = std::max(c0.a, c1.a) * l, beta = std::fabs(c1.a - c0.a) * l;
    const double a2 = alpha * alpha, b2 = beta * beta;
    const double dc =
        std::max({std::fabs(c1.r - c0.r), std::fabs(c1.g - c0.g), std::fabs(c1.b - c0.b)});
    const double bound =
        dc * (a2 * a2 * a2 + 15 * a2 * a2 * beta + 45 * a2 * b2 + 15 * b2 * beta) / 30240;
    const double err =
        std::max({std::fabs(acc.r - e.r), std::fabs(acc.g - e.g), std::fabs(acc.b - e.b)});
    ASSERT_LE(err, bound + 1e-13) << c0.a << " " << c1.a << " " << l;
    ASSERT_NEAR(acc.t, e.a, 1e-15 + 1e-12 * e.a);
  }
}

// --tolerance E bounds the pixel, not the piece (docs/accuracy.md, "The
// per-pixel tolerance"): a ray is a chain of segments (random lengths, the
// scalar a continuous random walk, as a walk through a mesh sees it),
// integrated by auto and stopped at the cut-off E / 10 as pray_trace_ray
// stops it, with the integration's share E - E / 10 (FrameContext::
// integration_budget).  Against the reference over the whole chain, every
// chain's RGBA error stays within E, and within its own bound (PrayAccum::
// err, rounding aside); some chain comes near E (the bound is not vacuous).
template <class Real>
struct ChainRun {
  double worst_over_e = 0;      // max over chains of error / E
  double worst_over_bound = 0;  // max of error / (err + rounding)
  int cheap = 0, exact = 0;
};

template <class Real>
ChainRun<Real> run_chains(const char* tf_name, double density, double e, unsigned seed) {
  using Km = KernelMath<Real>;
  const auto loaded = load_transfer_function(tf_name);
  const auto tf = loaded.packed(density);
  const int n = loaded.size();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  typename Km::Optics o{};
  o.tf = tf.data();
  o.tf_n = n;
  o.integrator = PRAY_INTEGRATOR_AUTO;
  const double cutoff = e / 10;
  o.tolerance = Real(e - cutoff);
  const double rounding = std::is_same<Real, float>::value ? 2e-6 : 1e-12;
  ChainRun<Real> run;
  for (int chain = 0; chain < 400; ++chain) {
    const int segments = 1 + int(u(rng) * 300);
    const double mean_len = std::pow(10.0, -3 + 2 * u(rng));
    double s = u(rng);
    const double step = std::pow(10.0, -3 + 2 * u(rng));
    std::array<double, 3> rgb{0, 0, 0};
    double t = 1;
    typename Km::Accum acc = Km::accum_init();
    bool stopped = false;
    for (int i = 0; i < segments; ++i) {
      const double len = mean_len * 2 * u(rng);
      double s1 = s + step * (2 * u(rng) - 1);
      s1 = std::min(1.0, std::max(0.0, s1));
      const Real rs0 = Real(s), rs1 = Real(s1), rlen = Real(len);
      ReferenceIntegrator{tf.data(), n}.segment(double(rlen), double(rs0), double(rs1), rgb, t);
      if (!stopped) {
        Km::integrate(&acc, &o, rlen, rs0, rs1);
        if (acc.t <= Real(cutoff)) {  // pray_trace_ray's cut-off
          acc.err += acc.t;
          stopped = true;
        }
      }
      s = s1;
    }
    const double err =
        std::max({std::fabs(double(acc.r) - rgb[0]), std::fabs(double(acc.g) - rgb[1]),
                  std::fabs(double(acc.b) - rgb[2]), std::fabs(double(acc.t) - t)});
    EXPECT_LE(err, e) << tf_name << " density " << density << " E " << e << " chain " << chain;
    EXPECT_LE(double(acc.err), e * (1 + 1e-6)) << tf_name << " chain " << chain;
    run.worst_over_e = std::max(run.worst_over_e, err / e);
    run.worst_over_bound = std::max(run.worst_over_bound, err / (double(acc.err) + rounding));
    run.cheap += int(acc.cheap_pieces), run.exact += int(acc.exact_pieces);
  }
  return run;
}

TEST(Integrator, AutoHoldsEveryPixelToItsTolerance) {
  double worst = 0;
  for (const double e : {1e-2, 1e-3, 1e-4}) {
    for (const char* tf : {"bands", "rainbow", "fire"}) {
      for (const double density : {0.3, 3.0, 30.0}) {
        const auto d = run_chains<double>(tf, density, e, 17);
        const auto f = run_chains<float>(tf, density, e, 17);
        EXPECT_LE(d.worst_over_bound, 1.0) << tf << " " << density << " " << e;
        EXPECT_GT(d.cheap, d.exact) << tf << " " << density << " " << e;  // not all closed forms
        worst = std::max({worst, d.worst_over_e, f.worst_over_e});
      }
    }
  }
  EXPECT_GT(worst, 0.1);  // somewhere the error reaches a tenth of E
}

}  // namespace
}  // namespace pray
