// host/tiling/cost_map.h — the rendering cost of a frame on a grid of cells,
// the estimate for the next one (section 4.1.1: frame-to-frame coherence).
// Owns: the cost raster (steps of the rays of each cell, or their path length
// inside the mesh as in the dissertation; a grid of side 1 is per pixel),
// fast rectangle sums over pixel rectangles (summed-area table; a cell's cost
// spread evenly over its pixels where a rectangle cuts it), and the estimate
// error of Figs 5.8-5.10.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "tiling/cell_grid.h"
#include "tiling/tile.h"

namespace pray {

enum class CostMeasure { Steps, Path };

class CostMap {
 public:
  CostMap() = default;
  // Per pixel (a grid of side 1).
  CostMap(int width, int height, std::vector<double> cost);
  // Refills this map in place, reusing its storage: cost_of(i) is the cost
  // of cell i = row * grid.cols() + col.
  template <class CostOf>
  void refill(const CellGrid& grid, CostOf cost_of) {
    grid_ = grid;
    const size_t cols = size_t(grid.cols()), rows = size_t(grid.rows());
    cost_.resize(cols * rows);
    const size_t w1 = cols + 1;
    integral_.resize(w1 * (rows + 1));
    std::fill_n(integral_.begin(), w1, 0.0);
    for (size_t y = 0, i = 0; y < rows; ++y) {  // one pass: costs and their sums
      double row = 0;
      integral_[(y + 1) * w1] = 0.0;
      for (size_t x = 0; x < cols; ++x, ++i) {
        cost_[i] = cost_of(i);
        row += cost_[i];
        integral_[(y + 1) * w1 + x + 1] = integral_[y * w1 + x + 1] + row;
      }
    }
  }
  template <class CostOf>
  void refill(int width, int height, CostOf cost_of) {
    refill(CellGrid{width, height, 1}, cost_of);
  }

  int width() const { return grid_.width; }  // pixels
  int height() const { return grid_.height; }
  const CellGrid& grid() const { return grid_; }
  bool empty() const { return cost_.empty(); }
  double total() const { return rect_sum(0, 0, grid_.width, grid_.height); }
  // Sum over the pixels [x0, x1) x [y0, y1), O(1).
  double rect_sum(int x0, int y0, int x1, int y1) const;
  double tile_cost(const Tile& t) const { return rect_sum(t.x0, t.y0, t.x1, t.y1); }
  const std::vector<double>& values() const { return cost_; }  // per cell

 private:
  // The sum over the pixels [0, x) x [0, y): the summed-area table's value,
  // interpolated bilinearly inside a cell (its cost is even over its pixels).
  double integral(int x, int y) const;
  CellGrid grid_;
  std::vector<double> cost_;
  std::vector<double> integral_;  // (cols+1) x (rows+1) summed-area table
};

// Mean relative error of an estimate per cell (per pixel on a grid of side
// 1): |estimated - actual| / actual over the cells whose actual cost is > 0,
// and 1 (a full miss) for each cell estimated at >= kPredictedBusy that came
// out empty.  Negative when grids differ or no cell counts.
constexpr double kPredictedBusy = 0.5;  // half a step (or half a pixel of path)
double estimate_error(const CostMap& estimated, const CostMap& actual);

}  // namespace pray
