#include "optics/preintegration.h"

#include <algorithm>
#include <cmath>

#include "optics/transfer_function.h"
#include "util/kernel_math.h"

namespace pray {

namespace {

// int_{s0}^{s1} a(s) ds of the piecewise-linear extinction (exact trapezoids).
double extinction_integral(const std::vector<float>& tf, int n, double s0, double s1) {
  if (s1 < s0) std::swap(s0, s1);
  std::vector<double> cuts{s0};
  for (int k = 0; k < n; ++k)
    if (tf[5 * size_t(k)] > s0 && tf[5 * size_t(k)] < s1) cuts.push_back(tf[5 * size_t(k)]);
  cuts.push_back(s1);
  double sum = 0;
  for (size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double a = km::pray_tf_eval_d(tf.data(), n, cuts[i]).a;
    const double b = km::pray_tf_eval_d(tf.data(), n, cuts[i + 1]).a;
    sum += (a + b) / 2 * (cuts[i + 1] - cuts[i]);
  }
  return sum;
}

}  // namespace

std::vector<float> build_preintegration_table(const std::vector<float>& tf, int n, double length) {
  const int points = transfer_table_points(tf);
  std::vector<float> table(size_t(n) * size_t(n) * 4, 0.0f);
  km::PrayOptics_d optics{};
  optics.tf = tf.data();
  optics.tf_n = points;
  optics.integrator = PRAY_INTEGRATOR_EXACT;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double sf = double(i) / (n - 1), sb = double(j) / (n - 1);
      const double mean_a = i == j ? km::pray_tf_eval_d(tf.data(), points, sf).a
                                   : extinction_integral(tf, points, sf, sb) / std::fabs(sb - sf);
      km::PrayAccum_d acc = km::pray_accum_init_d();
      km::pray_integrate_segment_d(&acc, &optics, length, sf, sb);
      const double alpha = -std::expm1(-mean_a * length);
      float* e = &table[(size_t(i) * size_t(n) + size_t(j)) * 4];
      if (alpha > 1e-12) {
        e[0] = float(acc.r / alpha), e[1] = float(acc.g / alpha), e[2] = float(acc.b / alpha);
      } else {  // no absorption, no emission: any colour; the midpoint's
        const auto c = km::pray_tf_eval_d(tf.data(), points, (sf + sb) / 2);
        e[0] = float(c.r), e[1] = float(c.g), e[2] = float(c.b);
      }
      e[3] = float(mean_a);
    }
  return table;
}

double characteristic_segment_length(const TetMesh& mesh) {
  if (mesh.tets.empty()) return 1.0;
  double volume = 0;
  for (const auto& t : mesh.tets) {
    float p[4][3];
    for (int k = 0; k < 4; ++k) {
      const Vertex& v = mesh.vertices[size_t(t.v[k])];
      p[k][0] = v.x, p[k][1] = v.y, p[k][2] = v.z;
    }
    volume += std::fabs(tet_volume6(p[0], p[1], p[2], p[3])) / 6;
  }
  return 0.6 * std::cbrt(volume / double(mesh.tets.size()));
}

}  // namespace pray
