#include "tiling/cost_map.h"

#include <cmath>
#include <utility>

namespace pray {

CostMap::CostMap(int width, int height, std::vector<double> cost) : cost_(std::move(cost)) {
  refill(width, height, [this](size_t i) { return cost_[i]; });
}

double CostMap::integral(int x, int y) const {
  const int side = grid_.side;
  // cell index and the fraction of it [0, p) covers, along one axis of n pixels
  const auto locate = [side](int p, int n, int cells, int& index, double& fraction) {
    index = p / side;
    fraction = 0;
    if (index >= cells) {
      index = cells;
      return;
    }
    const int length = std::min(side, n - index * side);
    fraction = double(p - index * side) / double(length);
  };
  int i = 0, j = 0;
  double tx = 0, ty = 0;
  locate(x, grid_.width, grid_.cols(), i, tx);
  locate(y, grid_.height, grid_.rows(), j, ty);
  const size_t w1 = size_t(grid_.cols()) + 1;
  const auto at = [&](int a, int b) { return integral_[size_t(b) * w1 + size_t(a)]; };
  double s = at(i, j);
  if (tx > 0) s += tx * (at(i + 1, j) - at(i, j));
  if (ty > 0) s += ty * (at(i, j + 1) - at(i, j));
  if (tx > 0 && ty > 0) s += tx * ty * (at(i + 1, j + 1) - at(i + 1, j) - at(i, j + 1) + at(i, j));
  return s;
}

double CostMap::rect_sum(int x0, int y0, int x1, int y1) const {
  if (cost_.empty() || x1 <= x0 || y1 <= y0) return 0;
  return integral(x1, y1) - integral(x0, y1) - integral(x1, y0) + integral(x0, y0);
}

double estimate_error(const CostMap& estimated, const CostMap& actual) {
  if (estimated.empty() || actual.empty() || estimated.grid() != actual.grid()) return -1;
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
