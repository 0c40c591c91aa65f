#include "tiling/regular.h"

#include <algorithm>

namespace pray {

std::vector<Tile> regular_tiles(int width, int height, int n) {
  n = std::max(1, std::min({n, width, height}));
  std::vector<Tile> tiles;
  tiles.reserve(size_t(n) * size_t(n));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      tiles.push_back({int(int64_t(width) * i / n), int(int64_t(height) * j / n),
                       int(int64_t(width) * (i + 1) / n), int(int64_t(height) * (j + 1) / n)});
  return tiles;
}

}  // namespace pray
