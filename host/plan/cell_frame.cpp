#include "plan/cell_frame.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "shared/types.h"

namespace pray {
namespace {

uint64_t unsigned_units(double v, double unit) {
  const double q = std::round(v / unit);
  return q > 0 ? (q < 1.8e19 ? uint64_t(q) : std::numeric_limits<uint64_t>::max()) : 0;
}

int64_t signed_units(double v, double unit) {
  if (!std::isfinite(v)) return 0;
  const double q = std::round(v / unit);
  return int64_t(std::clamp(q, -9.0e18, 9.0e18));
}

}  // namespace

void CellFrame::reset(const CellGrid& grid, const Camera& camera, bool warp_inputs,
                      bool path_cost) {
  grid_ = grid;
  grid_cols_ = size_t(std::max(0, grid.cols()));
  side_shift_ = -1;
  for (int k = 0; k < 31 && grid.side > 0; ++k)
    if (grid.side == 1 << k) side_shift_ = k;
  camera_ = camera;
  warp_inputs_ = warp_inputs;
  path_cost_ = path_cost;
  // A pixel's worth of depth at the focal plane: 1/scale in both lenses
  // (parallel: world units; perspective: d(depth_scale / d) at d = depth_scale).
  depth_unit_ = 1.0 / (kSubpixels * (camera.scale > 0 ? camera.scale : 1.0));
  pixels_per_unit_ = camera.pixels_per_unit() > 0 ? camera.pixels_per_unit() : 1.0;
  length_unit_ = 1.0 / (kSubpixels * pixels_per_unit_);
  cells_.assign(grid.count(), CellRays{});
}

void CellFrame::add(const PixelRay& p) {
  if (!(p.status & PRAY_RAY_ENTERED)) return;
  const bool two_spans =
      std::isfinite(p.last_depth) && p.path_before_last > 0 && p.path_before_last < p.path;
  const RayKind kind = (p.status & PRAY_RAY_TERMINATED) ? RayKind::Stopped
                       : two_spans                      ? RayKind::TwoSpans
                                                        : RayKind::OneSpan;
  int cx, cy, ox, oy;  // the ray's cell and its offsets in it
  if (side_shift_ >= 0) {
    cx = p.col >> side_shift_, cy = p.row >> side_shift_;
    ox = p.col & (grid_.side - 1), oy = p.row & (grid_.side - 1);
  } else {
    cx = p.col / grid_.side, cy = p.row / grid_.side;
    ox = p.col % grid_.side, oy = p.row % grid_.side;
  }
  RayBundle& b = cells_[size_t(cy) * grid_cols_ + size_t(cx)][size_t(kind)];
  ++b.rays;
  b.cost += path_cost_ ? unsigned_units(double(p.path) * pixels_per_unit_, cost_unit())
                       : uint64_t(p.steps);
  if (!warp_inputs_) return;
  b.cols += uint64_t(ox);
  b.rows += uint64_t(oy);
  b.depth += signed_units(p.entry_depth, depth_unit_);
  b.path += unsigned_units(p.path, length_unit_);
  if (kind == RayKind::TwoSpans) {
    b.before += unsigned_units(p.path_before_last, length_unit_);
    b.last_depth += signed_units(p.last_depth, depth_unit_);
  }
}

void CellFrame::add(const CellFrame& o) {
  for (size_t i = 0; i < cells_.size() && i < o.cells_.size(); ++i)
    for (int k = 0; k < kRayKinds; ++k) {
      RayBundle& a = cells_[i][size_t(k)];
      const RayBundle& b = o.cells_[i][size_t(k)];
      a.rays += b.rays, a.cost += b.cost, a.cols += b.cols, a.rows += b.rows;
      a.depth += b.depth, a.path += b.path, a.before += b.before, a.last_depth += b.last_depth;
    }
}

double CellFrame::cost(size_t cell) const {
  uint64_t c = 0;
  for (const RayBundle& b : cells_[cell]) c += b.cost;
  return double(c) * cost_unit();
}

uint32_t CellFrame::rays(size_t cell) const {
  uint32_t n = 0;
  for (const RayBundle& b : cells_[cell]) n += b.rays;
  return n;
}

void CellFrame::cost_map(CostMap& out) const {
  out.refill(grid_, [this](size_t i) { return cost(i); });
}

void CellFrame::ray_map(CostMap& out) const {
  out.refill(grid_, [this](size_t i) { return double(rays(i)); });
}

}  // namespace pray
