// host/util/memory.h — how much memory a render needs and how much it may have.
// Owns: available memory (MemAvailable, cgroup v1/v2 limits, PRAY_MEMORY_LIMIT),
// the estimate of what loading a mesh and rendering a frame allocate (modelled
// on FrameBuffers, CostMap, EntryLists, the tile workers and the OpenCL
// batches), and the check that refuses a job before any work starts.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace pray {

struct AvailableMemory {
  uint64_t bytes = 0;  // what this process may still allocate
  std::string source;  // where the figure comes from, for messages: "MemAvailable", ...
};

// The smallest of: /proc/meminfo MemAvailable; for each cgroup (v2, or v1
// "memory") on the way from this process's cgroup to the root, its limit
// minus its usage, page cache that can be dropped not counted as used; and
// PRAY_MEMORY_LIMIT (bytes, or with a K/M/G/T suffix: an explicit budget,
// e.g. for a shared node).  `root` prefixes /proc and /sys (tests point it at
// a fake tree).  With nothing readable, the bytes are UINT64_MAX.
AvailableMemory available_memory(const std::string& root = "");

// "123", "64K", "1.5G", "2T" (binary units, optional trailing 'B' or "iB")
// -> bytes; nullopt for anything else, including the cgroup word "max".
std::optional<uint64_t> parse_byte_count(std::string_view text);
// "512 B", "1.0 KiB", "11.2 GiB": one decimal, binary units.
std::string format_bytes(uint64_t bytes);

// The OpenCL backend's batch shape (host/render/opencl), here so that the
// estimate below and the backend share it: at most kOpenClBatchPixels pixels
// per batch, kOpenClEntrySlots entry slots per pixel in its one-pass
// projection.
constexpr int64_t kOpenClBatchPixels = int64_t(1) << 18;
constexpr int kOpenClEntrySlots = 4;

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

// Peak while loading a mesh file of `file_bytes` and building it: the file
// in memory plus a lower bound of what its records parse into (so that the
// check refuses only files that cannot fit).
uint64_t estimate_load_memory(uint64_t file_bytes);
// Peak of build_mesh() for a loaded mesh: the raw arrays, the face table and
// the render-ready arrays, alive together.
uint64_t estimate_build_memory(int64_t vertices, int64_t tets);

// Throws InputError "<who>: <what> needs <n>, <m> available (<source>)" when
// `needed` exceeds `available`, e.g. "--size 65536: the frame needs 96.0 GiB,
// 11.2 GiB available (MemAvailable)".
void check_memory(const std::string& who, const std::string& what, uint64_t needed,
                  const AvailableMemory& available);
// check_memory for a render: `who` is the --size (or the mesh, when the mesh
// is the larger part); the message breaks the estimate down.
void check_render_memory(const RenderShape& shape, const std::string& mesh_label,
                         const AvailableMemory& available);

}  // namespace pray
