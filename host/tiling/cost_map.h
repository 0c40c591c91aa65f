// host/tiling/cost_map.h — per-pixel rendering cost of a frame, the estimate
// for the next one (section 4.1.1: frame-to-frame coherence).
// Owns: the cost raster (steps of each ray, or its path length inside the
// mesh as in the dissertation), fast rectangle sums (summed-area table), and
// the estimate error of Figs 5.8-5.10.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "tiling/tile.h"

namespace pray {

enum class CostMeasure { Steps, Path };

class CostMap {
 public:
  CostMap() = default;
  CostMap(int width, int height, std::vector<double> cost);

  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return cost_.empty(); }
  double at(int x, int y) const { return cost_[size_t(y) * size_t(width_) + size_t(x)]; }
  double total() const { return rect_sum(0, 0, width_, height_); }
  // Sum over [x0, x1) x [y0, y1), O(1).
  double rect_sum(int x0, int y0, int x1, int y1) const;
  double tile_cost(const Tile& t) const { return rect_sum(t.x0, t.y0, t.x1, t.y1); }
  const std::vector<double>& values() const { return cost_; }

 private:
  int width_ = 0, height_ = 0;
  std::vector<double> cost_;
  std::vector<double> integral_;  // (width+1) x (height+1) summed-area table
};

// Mean over pixels with actual cost > 0 of |estimated - actual| / actual.
// Null (negative) when sizes differ or no pixel has a cost.
double estimate_error(const CostMap& estimated, const CostMap& actual);

}  // namespace pray
