// host/render/opencl/batch.h — the shape of the OpenCL backend's batches,
// shared by the backend (opencl_backend.cpp) and the memory estimate
// (render/render_memory.cpp), which must not need OpenCL to be built.
#pragma once

#include <cstdint>

namespace pray {

// At most kOpenClBatchPixels pixels per batch.
constexpr int64_t kOpenClBatchPixels = int64_t(1) << 18;
// Entry slots per pixel of the one-pass projection: a ray enters the mesh
// once per front boundary face it crosses, 1-2 times on most scenes (shell,
// post: 2), so 4 slots cover nearly every batch; a batch with a pixel that
// has more is projected again into per-pixel lists.
constexpr int kOpenClEntrySlots = 4;

}  // namespace pray
