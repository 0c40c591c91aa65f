#include "tiling/cost_map.h"

#include <cmath>
#include <utility>

namespace pray {

CostMap::CostMap(int width, int height, std::vector<double> cost) : cost_(std::move(cost)) {
  refill(width, height, [this](size_t i) { return cost_[i]; });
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
    } else if (e[i] >= kPredictedBusy) {  // predicted busy, came out empty: a full miss
      sum += 1;
      ++n;
    }
  return n ? sum / double(n) : -1;
}

}  // namespace pray
