// host/plan/cell_frame.h — what a rendered frame taught the planner, per cell
// of the estimate's grid (tiling/cell_grid.h): the inputs of the next frame's
// estimate, summed over the rays of each cell by whoever rendered them.
// Owns: the per-cell sums (rays, cost, where in the cell they were, their
// entry depths and paths, split by the kind of ray the warp moves
// differently: run to their end in one span, in two spans, or stopped by the
// opacity cut-off), kept as integers in fixed units so that sums from any
// number of leaders, in any order, are bitwise those of one process.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "tiling/cell_grid.h"
#include "tiling/cost_map.h"
#include "view/camera.h"

namespace pray {

// How the warp moves a ray (plan/estimate_warp.h): as mass along its path
// (one span, or two: it left the mesh and came back), or as a value from its
// walked path's middle (stopped by the opacity cut-off).
enum class RayKind : int { OneSpan = 0, TwoSpans = 1, Stopped = 2 };
constexpr int kRayKinds = 3;

// The rays of one kind in one cell, summed.
struct RayBundle {
  uint32_t rays = 0;
  uint64_t cost = 0;            // in CellFrame::cost_unit
  uint64_t cols = 0, rows = 0;  // the rays' pixel offsets from the cell's corner
  int64_t depth = 0;            // entry depths, in CellFrame::depth_unit
  uint64_t path = 0;            // paths inside the mesh, in CellFrame::length_unit
  uint64_t before = 0;          // two spans: the paths before the last entry (length_unit)
  int64_t last_depth = 0;       // two spans: the last entries' depths (depth_unit)
  bool operator==(const RayBundle& o) const {
    return rays == o.rays && cost == o.cost && cols == o.cols && rows == o.rows &&
           depth == o.depth && path == o.path && before == o.before && last_depth == o.last_depth;
  }
};
using CellRays = std::array<RayBundle, kRayKinds>;

// One rendered pixel as the cells take it.
struct PixelRay {
  int col = 0, row = 0;
  uint8_t status = 0;          // PRAY_RAY_* bits
  uint32_t steps = 0;          // tetrahedron steps
  float path = 0;              // world length inside the mesh
  float entry_depth = 0;       // screen depth of its entry (NaN: unknown, taken as 0)
  float last_depth = 0;        // of its last entry (NaN: one span)
  float path_before_last = 0;  // walked before the last entry (0: one span)
};

class CellFrame {
 public:
  // Empty cells on `grid` for a frame seen by `camera`.  `warp_inputs`: keep
  // what the warp needs (positions, depths, paths), else rays and cost only.
  // `path_cost`: the cost is the path length in pixels (--cost path), else
  // the steps.
  void reset(const CellGrid& grid, const Camera& camera, bool warp_inputs, bool path_cost);

  // Adds a rendered pixel's ray (pixels whose ray did not enter add nothing).
  void add(const PixelRay& ray);
  // Adds another part of the same frame (a leader's cells).
  void add(const CellFrame& other);

  const CellGrid& grid() const { return grid_; }
  const Camera& camera() const { return camera_; }
  bool warp_inputs() const { return warp_inputs_; }
  bool path_cost() const { return path_cost_; }
  std::vector<CellRays>& cells() { return cells_; }
  const std::vector<CellRays>& cells() const { return cells_; }

  // A cell's cost in the estimate's units (steps, or pixels of path) and rays.
  double cost(size_t cell) const;
  uint32_t rays(size_t cell) const;
  // The cells' costs and rays as maps for rectangle sums.
  void cost_map(CostMap& out) const;
  void ray_map(CostMap& out) const;

  // The fixed units of the sums: a cost unit (1 step, or 1/16 pixel of
  // path), a depth unit and a length unit (1/16 pixel at the camera's
  // scale: screen depths and world lengths).
  double cost_unit() const { return path_cost_ ? 1.0 / kSubpixels : 1.0; }
  double depth_unit() const { return depth_unit_; }
  double length_unit() const { return length_unit_; }

 private:
  static constexpr double kSubpixels = 16;
  CellGrid grid_;
  // grid_'s columns, and log2 of its side where that is a power of two
  // (else -1): add() finds a ray's cell and offsets without dividing.
  size_t grid_cols_ = 0;
  int side_shift_ = -1;
  Camera camera_;
  bool warp_inputs_ = false, path_cost_ = false;
  double depth_unit_ = 1, length_unit_ = 1, pixels_per_unit_ = 1;
  std::vector<CellRays> cells_;
};

}  // namespace pray
