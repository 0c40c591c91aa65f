// host/render/frame_cells.h — a rendered frame's buffers as the planner's
// cells: what whoever rendered some tiles tells the next frame's estimate.
// Owns: the per-pixel pass over the tiles a process rendered (entry depths
// from the entry faces, screen/entry_depth.h) into plan/cell_frame.h's sums,
// spread over the process's cores; a leader sends the sums, not the pixels.
#pragma once

#include <vector>

#include "plan/cell_frame.h"
#include "render/frame.h"
#include "tiling/tile.h"

namespace pray {

// Adds the rays of `tiles` of `buffers` (rendered with `ctx`) to `cells`
// (reset for the frame: its grid and camera).  A pixel of two of the tiles
// counts once per tile: tiles do not overlap.
void add_frame_cells(const FrameBuffers& buffers, const FrameContext& ctx,
                     const std::vector<Tile>& tiles, CellFrame& cells);

}  // namespace pray
