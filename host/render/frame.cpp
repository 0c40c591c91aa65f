#include "render/frame.h"

#include <algorithm>

#include "util/parallel.h"

namespace pray {

void FrameBuffers::reset(int width, int height, const std::vector<Tile>& tiles, bool whole_image,
                         int threads) {
  const size_t pixels = size_t(width) * size_t(height);
  const bool sized = image.width == width && image.height == height &&
                     image.rgba.size() == 4 * pixels && steps.size() == pixels &&
                     path.size() == pixels && status.size() == pixels && entry.size() == pixels &&
                     last_entry.size() == pixels && path_before_last.size() == pixels;
  if (!sized) {
    resize(width, height);
    return;
  }
  const size_t parts = size_t(std::max(1, threads));
  run_on_threads(parts, [&](size_t part) {
    if (whole_image) {
      const size_t begin = 4 * pixels * part / parts, end = 4 * pixels * (part + 1) / parts;
      std::fill(image.rgba.begin() + ptrdiff_t(begin), image.rgba.begin() + ptrdiff_t(end), 0.0f);
    }
    for (size_t t = part; t < tiles.size(); t += parts) {
      const Tile& tile = tiles[t];
      const int x0 = std::clamp(tile.x0, 0, width), x1 = std::clamp(tile.x1, 0, width);
      if (x0 >= x1) continue;
      const size_t n = size_t(x1 - x0);
      for (int y = std::max(tile.y0, 0); y < std::min(tile.y1, height); ++y) {
        const size_t i = size_t(y) * size_t(width) + size_t(x0);
        if (!whole_image) std::fill_n(image.rgba.begin() + ptrdiff_t(4 * i), 4 * n, 0.0f);
        std::fill_n(steps.begin() + ptrdiff_t(i), n, 0u);
        std::fill_n(path.begin() + ptrdiff_t(i), n, 0.0f);
        std::fill_n(status.begin() + ptrdiff_t(i), n, uint8_t(0));
        std::fill_n(entry.begin() + ptrdiff_t(i), n, -1);
        std::fill_n(last_entry.begin() + ptrdiff_t(i), n, -1);
        std::fill_n(path_before_last.begin() + ptrdiff_t(i), n, 0.0f);
      }
    }
  });
}

void FrameBuffers::clear_image(const std::vector<Tile>& tiles) {
  const int width = image.width, height = image.height;
  for (const Tile& tile : tiles) {
    const int x0 = std::clamp(tile.x0, 0, width), x1 = std::clamp(tile.x1, 0, width);
    if (x0 >= x1) continue;
    for (int y = std::max(tile.y0, 0); y < std::min(tile.y1, height); ++y)
      std::fill_n(image.rgba.begin() + ptrdiff_t(4 * (size_t(y) * size_t(width) + size_t(x0))),
                  4 * size_t(x1 - x0), 0.0f);
  }
}

}  // namespace pray
