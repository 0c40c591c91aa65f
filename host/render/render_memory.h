// host/render/render_memory.h — what rendering a frame allocates.
// Owns: the estimate of a rank's render memory, modelled on FrameBuffers,
// the cost maps, EntryLists, the tile workers and the OpenCL batches
// (render/opencl/batch.h), and the check that refuses a render before any
// work starts.
#pragma once

#include <cstdint>
#include <string>

#include "util/memory.h"

namespace pray {

// What one rank renders with.
struct RenderShape {
  int64_t width = 0, height = 0;
  int devices = 1;       // threads of cpu/reference, or OpenCL devices of this rank
  int64_t vertices = 0;  // the render-ready mesh (0 before it is loaded)
  int64_t tets = 0;
  int64_t external_faces = 0;  // boundary faces; 0: estimated from the tets
  bool double_precision = false;
  bool opencl = false;       // device buffers counted too (PoCL keeps them in host memory)
  bool project_all = false;  // ProjectionScheme::All: one whole-screen entry list
  int64_t tile_pixels = 0;   // the largest tile; 0: that of the default 16 x 16 grid
};

// Bytes, by what holds them.
struct MemoryEstimate {
  uint64_t frame = 0;    // full-frame buffers: image, per-pixel cost/status, cost maps
  uint64_t mesh = 0;     // the render-ready mesh, its screen vertices and visible faces
  uint64_t devices = 0;  // working sets of all devices together (entry lists, batches)
  uint64_t total() const { return frame + mesh + devices; }
};
MemoryEstimate estimate_render_memory(const RenderShape& shape);

// check_memory for a render: `who` is the --size (or the mesh, when the mesh
// is the larger part); the message breaks the estimate down.
void check_render_memory(const RenderShape& shape, const std::string& mesh_label,
                         const AvailableMemory& available);

}  // namespace pray
