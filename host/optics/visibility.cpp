#include "optics/visibility.h"

#include <algorithm>
#include <thread>

#include "util/parallel.h"

namespace pray {

bool tf_visible(const std::vector<float>& tf, int n, double lo, double hi) {
  if (n <= 0) return false;
  auto s = [&](int k) { return double(tf[5 * size_t(k)]); };
  auto a = [&](int k) { return tf[5 * size_t(k) + 4] != 0.0f; };
  // Below the first point and above the last the value is the end value.
  if (lo <= s(0) && a(0)) return true;
  if (hi >= s(n - 1) && a(n - 1)) return true;
  // Piece k spans [s_k, s_{k+1}]: it meets [lo, hi] unless it ends before lo
  // or starts after hi.
  for (int k = 0; k + 1 < n; ++k)
    if (s(k + 1) >= lo && s(k) <= hi && (a(k) || a(k + 1))) return true;
  return false;
}

std::vector<uint8_t> visible_tets(const TetMesh& mesh, const std::vector<float>& tf, int points,
                                  double widen) {
  const size_t n = mesh.tets.size();
  std::vector<uint8_t> visible(n, 0);
  const size_t workers =
      n < 100000 ? 1 : std::max<size_t>(1, std::min(8u, std::thread::hardware_concurrency()));
  const size_t chunk = (n + workers - 1) / workers;
  run_on_threads(workers, [&](size_t w) {
    for (size_t i = w * chunk; i < std::min(n, (w + 1) * chunk); ++i) {
      const PrayTet& t = mesh.tets[i];
      float lo = mesh.vertices[size_t(t.v[0])].s, hi = lo;
      for (int k = 1; k < 4; ++k) {
        const float v = mesh.vertices[size_t(t.v[k])].s;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      if (!mesh.tet_scalar.empty()) lo = hi = mesh.tet_scalar[i];  // cell data: one value
      visible[i] = tf_visible(tf, points, double(lo) - widen, double(hi) + widen);
    }
  });
  return visible;
}

double visibility_margin(int table_size) {
  // Float interpolation stays within a few ulps of [0, 1]'s values: 1e-6 is
  // ~8 ulps at 1.
  const double rounding = 1e-6;
  return table_size > 1 ? rounding + 1.0 / (table_size - 1) : rounding;
}

}  // namespace pray
