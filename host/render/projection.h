// host/render/projection.h — visible boundary faces and per-pixel entry lists
// (section 3.3.2 and 4.2).
// Owns: which boundary faces face the viewer, their pixel boxes and
// front-to-back order, and the projection of candidate faces into a tile:
// for every pixel the list of front faces its ray crosses, near to far (the
// ray's entry and re-entry points).  The containment test is the kernels'
// (kernels/shared/traverse.h: pray_ray_enter), so projection and traversal
// agree on every shared edge.  Which faces are candidates for a tile is the
// caller's business (faces-per-tile here, faces-per-quadtree in host/tiling).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "mesh/mesh.h"
#include "render/frame.h"

namespace pray {

struct VisibleFaces {
  std::vector<int32_t> code;                // (tet << 2) | local face
  std::vector<std::array<int32_t, 4>> box;  // pixel box: col0, row0, col1, row1 (inclusive)
  std::vector<float> depth;                 // nearest depth of the face (sort key)
  size_t size() const { return code.size(); }
};

// Boundary faces whose outward normal points towards the viewer, with a
// non-empty pixel box, sorted near to far (ties by face code).
template <class Real>
VisibleFaces find_visible_faces(const TetMesh& mesh, const std::vector<Real>& screen, int width,
                                int height);

// Faces-per-tile (4.2.1): indices of the visible faces whose box meets the
// tile, in visible order.
void faces_for_tile(const VisibleFaces& faces, const Tile& tile, std::vector<int32_t>& out);

// The candidate faces of each of one device's tiles (out[k] for tiles[list[k]],
// in visible order): faces-per-tile tests every face against every tile,
// O(m n); faces-per-quadtree (4.2.2) descends the device's sub-quadtree and
// prunes at the first node a face misses, O(m log n).  Quadtree needs a
// quadtree over the tiles (else faces-per-tile).  Not for ProjectionScheme::All.
void device_candidates(const VisibleFaces& faces, const std::vector<Tile>& tiles,
                       const std::vector<int>& list, ProjectionScheme scheme,
                       const SubQuadtree* quadtree, std::vector<std::vector<int32_t>>& out);

// Entry counts are 64-bit: a tile whose pixels re-enter the mesh many times
// (stacked slabs, a folded surface seen edge-on) can hold more than 2^31
// entries, and a 32-bit running total would wrap and write out of bounds.
template <class Real>
struct EntryLists {
  Tile region;                  // the pixels these lists cover
  std::vector<int64_t> offset;  // per pixel of region (row-major), size pixels+1
  std::vector<int32_t> face;    // face codes, per pixel near to far
  std::vector<Real> depth;      // depth of each entry
  // reused between tiles
  std::vector<int32_t> scratch_pixel, scratch_code;
  std::vector<Real> scratch_depth;

  int64_t entries() const { return int64_t(face.size()); }
};

// What every backend computes once per frame before its devices start: the
// screen vertices, the visible faces and, with the traditional scheme
// (ProjectionScheme::All), the whole-screen entry lists.
template <class Real>
struct FrameGeometry {
  VisibleFaces faces;
  EntryLists<Real> whole;
  bool project_all = false;
  double rotation_ms = 0, projection_ms = 0;
};
template <class Real>
void prepare_frame_geometry(const FrameContext& ctx, std::vector<Real>& screen,
                            FrameGeometry<Real>& geometry);

// The most entries one projection may hold.  project_faces throws this once
// a region's entries pass it, before the lists grow past what memory allows;
// the caller splits the region (tile_worker.h) or refuses the frame.
struct EntryBudgetExceeded : std::runtime_error {
  EntryBudgetExceeded(const Tile& r, int64_t budget)
      : std::runtime_error("entry lists over budget"), region(r), entries_budget(budget) {}
  Tile region;
  int64_t entries_budget;
};
constexpr int64_t kUnlimitedEntries = std::numeric_limits<int64_t>::max();

// Bytes an entry list holds per entry while it is built: face code and
// depth, and the push_back-grown scratch (pixel, code, depth) at up to twice
// its size.
constexpr int64_t entry_bytes(bool double_precision) {
  return double_precision ? 12 + 2 * 16 : 8 + 2 * 12;
}
// Entries each of `devices` working sets may hold, from the memory this
// process may still allocate (util/memory.h): half of it shared among the
// devices, never less than 2^16 entries, at most 2^31 - 1 (the OpenCL
// kernels index entries with 32-bit integers).
int64_t entry_budget(int devices, bool double_precision);

// Projects the candidate faces into `region`: only pixels inside the region
// are written (so a face spanning several tiles is never projected twice).
// Throws EntryBudgetExceeded when the region needs more than max_entries.
template <class Real>
void project_faces(const TetMesh& mesh, const std::vector<Real>& screen, const VisibleFaces& faces,
                   const int32_t* candidates, size_t count, const Tile& region, int height,
                   EntryLists<Real>& out, int64_t max_entries = kUnlimitedEntries);

}  // namespace pray
