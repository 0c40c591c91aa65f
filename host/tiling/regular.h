// host/tiling/regular.h — the traditional regular division of the screen
// (Figure 4.2): n x n equal tiles (the last row/column take the remainder).
#pragma once

#include <vector>

#include "tiling/tile.h"

namespace pray {

std::vector<Tile> regular_tiles(int width, int height, int n);

}  // namespace pray
