#include "tiling/cost_map.h"

#include <algorithm>
#include <cmath>

namespace pray {

CostMap::CostMap(int width, int height, std::vector<double> cost)
    : width_(width), height_(height), cost_(std::move(cost)) {
  build_integral();
}

void CostMap::build_integral() {
  const size_t w1 = size_t(width_) + 1;
  integral_.resize(w1 * (size_t(height_) + 1));
  std::fill_n(integral_.begin(), w1, 0.0);  // row 0; column 0 below
  for (int y = 0; y < height_; ++y) {
    integral_[(size_t(y) + 1) * w1] = 0.0;
    double row = 0;
    for (int x = 0; x < width_; ++x) {
      row += cost_[size_t(y) * size_t(width_) + size_t(x)];
      integral_[(size_t(y) + 1) * w1 + size_t(x) + 1] =
          integral_[size_t(y) * w1 + size_t(x) + 1] + row;
    }
  }
}

double CostMap::rect_sum(int x0, int y0, int x1, int y1) const {
  if (cost_.empty() || x1 <= x0 || y1 <= y0) return 0;
  const size_t w1 = size_t(width_) + 1;
  auto I = [&](int x, int y) { return integral_[size_t(y) * w1 + size_t(x)]; };
  return I(x1, y1) - I(x0, y1) - I(x1, y0) + I(x0, y0);
}

double estimate_error(const CostMap& estimated, const CostMap& actual) {
  if (estimated.empty() || actual.empty() || estimated.width() != actual.width() ||
      estimated.height() != actual.height())
    return -1;
  double sum = 0;
  int64_t n = 0;
  const auto& e = estimated.values();
  const auto& a = actual.values();
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i] > 0) {
      sum += std::fabs(e[i] - a[i]) / a[i];
      ++n;
    }
  return n ? sum / double(n) : -1;
}

}  // namespace pray
