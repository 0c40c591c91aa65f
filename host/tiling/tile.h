// host/tiling/tile.h — a rectangle of pixels, the unit of work distribution.
#pragma once

#include <cstdint>

namespace pray {

// [x0, x1) x [y0, y1), image coordinates (row 0 on top).
struct Tile {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int64_t pixels() const { return int64_t(x1 - x0) * int64_t(y1 - y0); }
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  bool intersects(int bx0, int by0, int bx1, int by1) const {  // inclusive box
    return bx0 < x1 && bx1 >= x0 && by0 < y1 && by1 >= y0;
  }
};

}  // namespace pray
