#include "optics/visibility.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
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

VisibleRanges::VisibleRanges(const std::vector<float>& tf, int n) {
  auto s = [&](int k) { return double(tf[5 * size_t(k)]); };
  auto a = [&](int k) { return tf[5 * size_t(k) + 4] != 0.0f; };
  for (int k = 0; k + 1 < n; ++k)
    if (!(s(k + 1) >= s(k))) throw std::invalid_argument("transfer table: s decreases");
  const double inf = std::numeric_limits<double>::infinity();
  // tf_visible's terms in increasing order of their start: the clamped value
  // below the first point, the pieces, the clamped value above the last.
  // Each is a closed interval that [lo, hi] meets when it starts at or
  // before hi and ends at or after lo.  One that starts at or before the end
  // of the last merged range joins it (closed intervals that touch make one).
  auto add = [&](double lo, double hi) {
    if (!ranges_.empty() && lo <= ranges_.back().hi)
      ranges_.back().hi = std::max(ranges_.back().hi, hi);
    else
      ranges_.push_back({lo, hi});
  };
  if (n <= 0) return;
  if (a(0)) add(-inf, s(0));
  for (int k = 0; k + 1 < n; ++k)
    if (a(k) || a(k + 1)) add(s(k), s(k + 1));
  if (a(n - 1)) add(s(n - 1), inf);
}

namespace {

// Threads for a pass over `n` items: one below 100,000.
size_t workers_for(size_t n) {
  return n < 100000 ? 1 : std::max<size_t>(1, std::min(8u, std::thread::hardware_concurrency()));
}

// The bits of seen(i) for the n tets, in chunks of whole words on threads:
// each word is one thread's, written once.
template <class Seen>
TetBits tet_bits(size_t n, const Seen& seen) {
  const size_t words = (n + 63) / 64, workers = workers_for(n);
  TetBits bits(words, 0);
  const size_t per = (words + workers - 1) / workers;
  run_on_threads(workers, [&](size_t c) {
    for (size_t w = c * per; w < std::min(words, (c + 1) * per); ++w) {
      const size_t first = w * 64, end = std::min(n, first + 64);
      uint64_t word = 0;
      for (size_t i = first; i < end; ++i)
        if (seen(i)) word |= uint64_t(1) << (i - first);
      bits[w] = word;
    }
  });
  return bits;
}

// The lowest and highest of value(i) for i < n, on threads; false when one
// is NaN (std::min and std::max would pass over it).
template <class Value>
bool value_range(size_t n, const Value& value, float& lo, float& hi) {
  const size_t workers = workers_for(n), per = (n + workers - 1) / workers;
  std::vector<float> los(workers, std::numeric_limits<float>::infinity());
  std::vector<float> his(workers, -std::numeric_limits<float>::infinity());
  std::vector<char> nan(workers, 0);
  run_on_threads(workers, [&](size_t c) {
    float l = los[c], h = his[c];
    bool any_nan = false;
    for (size_t i = c * per; i < std::min(n, (c + 1) * per); ++i) {
      const float v = value(i);
      l = std::min(l, v);
      h = std::max(h, v);
      any_nan |= std::isnan(v);
    }
    los[c] = l, his[c] = h, nan[c] = any_nan;
  });
  lo = *std::min_element(los.begin(), los.end());
  hi = *std::max_element(his.begin(), his.end());
  return std::none_of(nan.begin(), nan.end(), [](char x) { return x != 0; });
}

}  // namespace

TetBits visible_tets(const TetMesh& mesh, const std::vector<float>& tf, int points, double widen) {
  const VisibleRanges ranges(tf, points);
  const size_t n = mesh.tets.size();
  if (!mesh.tet_scalar.empty())  // cell data: a tet is seen by its own value
    return tet_bits(n, [&](size_t i) {
      const double v = mesh.tet_scalar[i];
      return ranges.meets(v - widen, v + widen);
    });
  // Each tet's widened interval ends at or above the lowest vertex value
  // plus the margin and starts at or below the highest minus it: when one
  // range meets every such interval, every tet is visible, and a pass over
  // the vertices (16 B each) answers for the pass over the tets (32 B and
  // four vertex reads each).
  float lo = 0, hi = 0;
  if (value_range(
          mesh.vertices.size(), [&](size_t i) { return mesh.vertices[i].s; }, lo, hi) &&
      ranges.meets_every(double(lo) + widen, double(hi) - widen)) {
    TetBits every((n + 63) / 64, ~uint64_t(0));
    if (n % 64 != 0) every.back() = (uint64_t(1) << (n % 64)) - 1;
    return every;
  }
  return tet_bits(n, [&](size_t i) {
    const PrayTet& t = mesh.tets[i];
    float l = mesh.vertices[size_t(t.v[0])].s, h = l;
    for (int k = 1; k < 4; ++k) {
      const float v = mesh.vertices[size_t(t.v[k])].s;
      l = std::min(l, v);
      h = std::max(h, v);
    }
    return ranges.meets(double(l) - widen, double(h) + widen);
  });
}

double visibility_margin(int table_size) {
  // Float interpolation stays within a few ulps of [0, 1]'s values: 1e-6 is
  // ~8 ulps at 1.
  const double rounding = 1e-6;
  return table_size > 1 ? rounding + 1.0 / (table_size - 1) : rounding;
}

}  // namespace pray
