#include "render/frame_cells.h"

#include <algorithm>
#include <limits>
#include <optional>

#include "screen/entry_depth.h"
#include "util/parallel.h"

namespace pray {

void add_frame_cells(const FrameBuffers& b, const FrameContext& ctx, const std::vector<Tile>& tiles,
                     CellFrame& cells) {
  const CellGrid& grid = cells.grid();
  const int width = b.image.width;
  const bool depths = cells.warp_inputs() && ctx.mesh;
  std::optional<EntryDepths> entry;
  if (depths) entry.emplace(*ctx.mesh, ctx.camera);
  // Bands of cell rows, each with the pixels of every tile in its rows: no
  // two threads add to one cell, and integer sums do not depend on the order.
  const size_t bands = size_t(std::clamp(usable_cpus(), 1, std::max(1, grid.rows())));
  run_on_threads(bands, [&](size_t band) {
    EntryDepths::Face first_face, last_face;  // the faces the last pixel entered by
    const int row0 = grid.rows() * int(band) / int(bands) * grid.side;
    const int row1 = std::min(grid.height, grid.rows() * int(band + 1) / int(bands) * grid.side);
    for (const Tile& t : tiles)
      for (int row = std::max(t.y0, row0); row < std::min(t.y1, row1); ++row)
        for (int col = t.x0; col < t.x1; ++col) {
          const size_t i = size_t(row) * size_t(width) + size_t(col);
          if (!b.status[i]) continue;
          PixelRay p;
          p.col = col, p.row = row, p.status = b.status[i], p.steps = b.steps[i];
          p.path = b.path[i];
          if (depths) {
            p.entry_depth = entry->at(b.entry[i], col, row, first_face);
            p.path_before_last = b.path_before_last[i];
            p.last_depth = b.last_entry[i] != b.entry[i]
                               ? entry->at(b.last_entry[i], col, row, last_face)
                               : std::numeric_limits<float>::quiet_NaN();
          }
          cells.add(p);
        }
  });
}

}  // namespace pray
