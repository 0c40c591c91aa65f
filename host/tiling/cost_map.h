// host/tiling/cost_map.h — per-pixel rendering cost of a frame, the estimate
// for the next one (section 4.1.1: frame-to-frame coherence).
// Owns: the cost raster (steps of each ray, or its path length inside the
// mesh as in the dissertation), fast rectangle sums (summed-area table), and
// the estimate error of Figs 5.8-5.10.
#pragma once

#include <algorithm>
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
  // Refills this map in place, reusing its storage (a frame-sized map is
  // rebuilt every frame: fresh allocations would fault in 16 MB of pages at
  // 1024^2): cost_of(i) is the cost of pixel i = y * width + x.
  template <class CostOf>
  void refill(int width, int height, CostOf cost_of) {
    width_ = width;
    height_ = height;
    cost_.resize(size_t(width) * size_t(height));
    const size_t w1 = size_t(width) + 1;
    integral_.resize(w1 * (size_t(height) + 1));
    std::fill_n(integral_.begin(), w1, 0.0);
    for (size_t y = 0, i = 0; y < size_t(height); ++y) {  // one pass: costs and their sums
      double row = 0;
      integral_[(y + 1) * w1] = 0.0;
      for (size_t x = 0; x < size_t(width); ++x, ++i) {
        cost_[i] = cost_of(i);
        row += cost_[i];
        integral_[(y + 1) * w1 + x + 1] = integral_[y * w1 + x + 1] + row;
      }
    }
  }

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

// Mean per-pixel relative error of an estimate: |estimated - actual| / actual
// over the pixels whose actual cost is > 0, and 1 (a full miss) for each
// pixel estimated at >= kPredictedBusy that came out empty.  Negative when
// sizes differ or no pixel counts.
constexpr double kPredictedBusy = 0.5;  // half a step (or half a pixel of path)
double estimate_error(const CostMap& estimated, const CostMap& actual);

}  // namespace pray
