#include "render/reference/reference_integrator.h"

#include <algorithm>
#include <cmath>

#include "util/kernel_math.h"

namespace pray {
namespace {

struct Piece {
  double len;
  double a0, a1;                 // extinction at both ends
  std::array<double, 3> c0, c1;  // colour at both ends
};

// Integrand c(u) a(u) exp(-tau(u)) for the three channels.
std::array<double, 3> emission_density(const Piece& p, double u) {
  const double w = u / p.len;
  const double a = p.a0 + (p.a1 - p.a0) * w;
  const double tau = p.a0 * u + (p.a1 - p.a0) * u * w / 2;
  const double k = a * std::exp(-tau);
  return {k * (p.c0[0] + (p.c1[0] - p.c0[0]) * w), k * (p.c0[1] + (p.c1[1] - p.c0[1]) * w),
          k * (p.c0[2] + (p.c1[2] - p.c0[2]) * w)};
}

// 5-point Gauss-Legendre on [lo, hi].
std::array<double, 3> gauss5(const Piece& p, double lo, double hi) {
  static constexpr double x[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                                  0.9061798459386640};
  static constexpr double w[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                  0.2369268850561891, 0.2369268850561891};
  const double mid = (lo + hi) / 2, half = (hi - lo) / 2;
  std::array<double, 3> sum{0, 0, 0};
  for (int i = 0; i < 5; ++i) {
    const auto f = emission_density(p, mid + half * x[i]);
    for (int c = 0; c < 3; ++c) sum[size_t(c)] += w[i] * f[size_t(c)];
  }
  for (auto& s : sum) s *= half;
  return sum;
}

std::array<double, 3> adaptive(const Piece& p, double lo, double hi,
                               const std::array<double, 3>& whole, int depth) {
  const double mid = (lo + hi) / 2;
  const auto left = gauss5(p, lo, mid), right = gauss5(p, mid, hi);
  double err = 0;
  for (int c = 0; c < 3; ++c)
    err = std::max(err, std::fabs(left[size_t(c)] + right[size_t(c)] - whole[size_t(c)]));
  if (err <= 1e-12 || depth >= 40)
    return {left[0] + right[0], left[1] + right[1], left[2] + right[2]};
  const auto l = adaptive(p, lo, mid, left, depth + 1);
  const auto r = adaptive(p, mid, hi, right, depth + 1);
  return {l[0] + r[0], l[1] + r[1], l[2] + r[2]};
}

}  // namespace

void ReferenceIntegrator::segment(double len, double s0, double s1, std::array<double, 3>& rgb,
                                  double& t) const {
  if (!(len > 0)) return;
  // Break points: control points strictly inside the scalar range, in ray order.
  std::array<double, 258> cuts;
  int ncuts = 0;
  cuts[size_t(ncuts++)] = 0;
  const double lo = std::min(s0, s1), hi = std::max(s0, s1);
  if (hi > lo) {
    for (int k = 0; k < n && ncuts < 257; ++k) {
      const int kk = s1 > s0 ? k : n - 1 - k;
      const double sk = tf[5 * kk];
      if (sk > lo && sk < hi) cuts[size_t(ncuts++)] = len * (sk - s0) / (s1 - s0);
    }
  }
  cuts[size_t(ncuts++)] = len;
  for (int i = 0; i + 1 < ncuts; ++i) {
    const double ua = cuts[size_t(i)], ub = cuts[size_t(i) + 1];
    if (!(ub > ua)) continue;
    const auto fa = km::pray_tf_eval_d(tf, n, s0 + (s1 - s0) * (ua / len));
    const auto fb = km::pray_tf_eval_d(tf, n, s0 + (s1 - s0) * (ub / len));
    const Piece p{ub - ua, fa.a, fb.a, {fa.r, fa.g, fa.b}, {fb.r, fb.g, fb.b}};
    const auto e = adaptive(p, 0, p.len, gauss5(p, 0, p.len), 0);
    for (int c = 0; c < 3; ++c) rgb[size_t(c)] += t * e[size_t(c)];
    t *= std::exp(-(p.a0 + p.a1) * p.len / 2);
  }
}

}  // namespace pray
