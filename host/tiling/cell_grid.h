// host/tiling/cell_grid.h — the grid of cells the estimate is kept on: the
// screen cut into squares of `side` pixels (the last column and row of cells
// narrower where the image is not a multiple of it), numbered row-major from
// the top left.  A cell is the quadtree's grain (its smallest tile, eq. 4.9's
// leaves never split below it), so what the planner reads of a frame grows
// with cells, not pixels.
#pragma once

#include <algorithm>
#include <cstddef>

#include "tiling/tile.h"

namespace pray {

struct CellGrid {
  int width = 0, height = 0;  // pixels
  int side = 1;               // pixels a cell side

  int cols() const { return side > 0 ? (width + side - 1) / side : 0; }
  int rows() const { return side > 0 ? (height + side - 1) / side : 0; }
  size_t count() const { return size_t(cols()) * size_t(rows()); }
  size_t cell_of(int x, int y) const {
    return size_t(y / side) * size_t(cols()) + size_t(x / side);
  }
  // The pixels of cell (col, row), clipped to the image.
  Tile rect(int col, int row) const {
    return {col * side, row * side, std::min(width, (col + 1) * side),
            std::min(height, (row + 1) * side)};
  }
  Tile rect(size_t cell) const {
    return rect(int(cell % size_t(cols())), int(cell / size_t(cols())));
  }
  bool operator==(const CellGrid& o) const {
    return width == o.width && height == o.height && side == o.side;
  }
  bool operator!=(const CellGrid& o) const { return !(*this == o); }
};

}  // namespace pray
