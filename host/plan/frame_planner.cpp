#include "plan/frame_planner.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include "plan/estimate_warp.h"
#include "schedule/schedule.h"
#include "shared/types.h"
#include "tiling/regular.h"
#include "util/timer.h"

namespace pray {
namespace {

// The per-pixel base cost of the estimate (ray set-up, projection): one
// step's worth, so that empty regions still weigh their pixels.
constexpr double kBasePixelCost = 1.0;

// Tiles a device gets on the first frame, which has no estimate to balance
// with; W0 (eq. 4.1) is the mean of these leaves' costs on every frame after.
constexpr int kFirstTilesPerDevice = 4;

// Enough tiles: Makespan (LPT) on the leaves' estimated costs leaves at most
// `target` imbalance (eq. 4.10) over `devices` devices, with at least
// `fewest` leaves a device.  One device is always balanced; a leaf costing
// more than a device may carry is never.
BalanceTest balance_test(int devices, double target, int fewest) {
  return [devices, target, fewest](const std::vector<double>& costs) {
    if (devices <= 1) return true;
    if (costs.size() < size_t(std::max(1, fewest)) * size_t(devices)) return false;
    double total = 0, largest = 0;
    for (const double c : costs) total += c, largest = std::max(largest, c);
    const double mean = total / devices;
    // the device with the largest leaf finishes no earlier than it
    if (largest > mean / (1 - target)) return false;
    return load_imbalance(device_loads(assign_makespan(costs, devices), costs)) <= target;
  };
}

std::vector<double> tile_costs(const std::vector<Tile>& tiles, const CostModel& model) {
  std::vector<double> c;
  c.reserve(tiles.size());
  for (const auto& t : tiles) c.push_back(model.cost(t));
  return c;
}

}  // namespace

double coefficient_of_variation(const std::vector<double>& v) {
  if (v.empty()) return 0;
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
  if (!(mean > 0)) return 0;
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / double(v.size())) / mean;
}

CellGrid PlannerOptions::cell_grid(int width, int height, int devices) const {
  const double balanced = std::max({devices, virtual_devices, 1});
  const double most_tiles = std::max(1, most_tiles_per_device) * balanced;
  // the side of a full tree's leaves when it has the most tiles allowed
  const double leaf_side = std::sqrt(double(width) * double(height) / most_tiles);
  int side = std::max(1, min_cell_side);
  while (2 * side <= leaf_side / cells_per_leaf_side && 2 * side <= max_cell_side) side *= 2;
  return {width, height, side};
}

namespace {

bool same_camera(const Camera& a, const Camera& b) {
  return a.rotation == b.rotation && a.center == b.center && a.scale == b.scale &&
         a.origin_x == b.origin_x && a.origin_y == b.origin_y && a.width == b.width &&
         a.height == b.height && a.perspective == b.perspective && a.depth_scale == b.depth_scale;
}

}  // namespace

void FramePlanner::prepare(const Camera& from, const Camera& to, const TetMesh* mesh, int width,
                           int height, int devices) {
  if (!mesh || !options_.warps(devices)) return;
  if (prepared_.size() >= kMostPrepared) {  // the oldest, never taken, dropped
    if (prepared_.front()->done.valid()) prepared_.front()->done.wait();
    prepared_.erase(prepared_.begin());
  }
  prepared_.push_back(std::make_unique<Prepared>());
  Prepared& p = *prepared_.back();
  p.from = from, p.to = to, p.mesh = mesh;
  p.grid = options_.cell_grid(width, height, devices);
  p.done = std::async(std::launch::async,
                      [&p] { visible_cells(*p.mesh, p.from, p.to, p.grid, p.visible, 2); });
}

// The frame's steps in order (the estimate warped or taken as it is, the
// tree of the frame before adjusted by Rule 1 or the first frame's full
// tree, the assignment, the plan's record): long because the steps share the
// plan in flight and the estimate it keeps a copy of.
const FramePlan& FramePlanner::plan(int width, int height, int devices,
                                    const std::vector<double>& weights, const Camera* camera,
                                    const TetMesh* mesh) {
  if (planned_ - observed_ >= std::clamp(options_.lag, 1, 2))
    throw std::logic_error("FramePlanner: frame " + std::to_string(planned_) +
                           " planned before frame " + std::to_string(observed_) + " was observed");
  Slot& slot = slots_[planned_ % 2];
  // the tree of the frame before, which Rule 1 adjusts (still in flight with lag 2)
  const std::unique_ptr<Decomposition>& previous = slots_[(planned_ + 1) % 2].decomposition;
  slot.frame = planned_;
  FramePlan p;
  p.cells = options_.cell_grid(width, height, devices);
  p.warp_inputs = options_.warps(devices);
  p.path_cost = options_.measure == CostMeasure::Path;
  const bool have_estimate = !estimate_.empty() && estimate_.grid() == p.cells;
  auto t0 = Clock::now();
  slot.used = nullptr;
  if (have_estimate && p.warp_inputs && camera && have_last_ && last_.warp_inputs() &&
      camera->width == width && camera->height == height) {
    const auto t_seen = Clock::now();
    const auto ready = std::find_if(prepared_.begin(), prepared_.end(), [&](const auto& q) {
      return mesh && q->mesh == mesh && q->grid == p.cells &&
             same_camera(q->from, last_.camera()) && same_camera(q->to, *camera);
    });
    if (ready != prepared_.end()) {
      if ((*ready)->done.valid()) (*ready)->done.get();  // rethrows its error
      std::swap(visible_, (*ready)->visible);
      prepared_.erase(ready);
      p.visibility_prepared = true;
    } else if (mesh) {
      visible_cells(*mesh, last_.camera(), *camera, p.cells, visible_, 4);
    }
    p.visibility_ms = ms_since(t_seen);
    const auto t_warp = Clock::now();
    warp_cells(last_, *camera, p.cells, options_.warp_points, mesh ? &visible_ : nullptr, scratch_);
    slot.estimate.refill(p.cells, [&](size_t i) { return scratch_[i]; });
    p.warp_ms = ms_since(t_warp);
    slot.used = &slot.estimate;
  } else if (have_estimate && options_.lag >= 2) {
    // a copy: the next observation replaces estimate_ before this frame's
    // measures the estimate's error
    slot.estimate = estimate_;
    slot.used = &slot.estimate;
  } else if (have_estimate) {
    slot.used = &estimate_;
  }
  const CostModel model{slot.used, kBasePixelCost};
  std::unique_ptr<Decomposition>& decomposition = slot.decomposition;
  if (options_.adaptive) {
    const bool same_screen = previous && previous->tree.node_count() > 0 &&
                             previous->tree.node(0).rect.x1 == width &&
                             previous->tree.node(0).rect.y1 == height;
    const int balanced_devices = std::max(devices, options_.virtual_devices);
    if (have_estimate && same_screen) {
      decomposition = std::make_unique<Decomposition>(adapt(
          previous->tree, model, options_.p, initial_leaves_,
          balance_test(balanced_devices, options_.balance_target, options_.fewest_tiles_per_device),
          balanced_devices > 1
              ? int(std::min<int64_t>(INT_MAX,
                                      int64_t(options_.most_tiles_per_device) * balanced_devices))
              : INT_MAX));
      p.critical_w = decomposition->critical_w;
    } else {  // first frame: full tree, all costs 1, a few tiles per device
      decomposition = std::make_unique<Decomposition>(
          first_decomposition(width, height, balanced_devices, 1,
                              std::max(options_.min_side, p.cells.side), kFirstTilesPerDevice));
      initial_leaves_ = int(decomposition->tiles.size());
    }
    p.tiles = decomposition->tiles;
    p.costs = decomposition->costs;
    p.decomposition = decomposition.get();
    std::vector<int> all(p.tiles.size());
    std::iota(all.begin(), all.end(), 0);
    p.quadtree = sub_quadtree(*decomposition, all);
    p.quadtree_height = decomposition->tree.height();
    p.rounds = decomposition->rounds;
  } else {
    p.tiles = regular_tiles(width, height, options_.regular_n);
    p.costs = tile_costs(p.tiles, model);
  }
  p.decomposition_ms = ms_since(t0);

  t0 = Clock::now();
  p.assignment = options_.assignment == Assignment::Random
                     ? assign_random(p.tiles.size(), devices, options_.seed + uint64_t(slot.frame))
                     : assign_makespan(p.costs, devices, weights);
  p.distribution_ms = ms_since(t0);
  slot.plan = std::move(p);
  ++planned_;
  return slot.plan;
}

FrameObservation FramePlanner::observe(CellFrame& frame) {
  if (observed_ >= planned_)
    throw std::logic_error("FramePlanner: frame " + std::to_string(observed_) +
                           " observed before it was planned");
  const Slot& slot = slots_[observed_ % 2];
  const FramePlan& plan = slot.plan;
  CostMap& actual = spare_;  // last frame's storage, refilled
  frame.cost_map(actual);
  FrameObservation o;
  if (slot.used) {
    const double err = estimate_error(*slot.used, actual);
    if (err >= 0) o.estimate_error = err;
  }

  const CostModel measured{&actual, kBasePixelCost};
  o.measured_costs = tile_costs(plan.tiles, measured);
  const int w = actual.width(), h = actual.height();
  const double cv_regular = coefficient_of_variation(tile_costs(regular_tiles(w, h, 32), measured));
  if (cv_regular > 0)
    o.tile_cost_stddev_vs_regular32 = coefficient_of_variation(o.measured_costs) / cv_regular;

  if (options_.virtual_devices > 0) {
    // The same policy on P simulated devices, judged by the measured costs.
    const auto virtual_assignment = options_.assignment == Assignment::Random
                                        ? assign_random(plan.tiles.size(), options_.virtual_devices,
                                                        options_.seed + uint64_t(slot.frame))
                                        : assign_makespan(plan.costs, options_.virtual_devices);
    o.virtual_loads = device_loads(virtual_assignment, o.measured_costs);
    o.virtual_load_imbalance = load_imbalance(o.virtual_loads);
    frame.ray_map(rays_);
    for (const auto& list : virtual_assignment) {
      double busy = 0;
      for (const int t : list) busy += rays_.tile_cost(plan.tiles[size_t(t)]);
      o.virtual_pixels.push_back(int64_t(std::llround(busy)));
    }
  }
  std::swap(estimate_, spare_);
  std::swap(last_, frame);
  have_last_ = true;
  ++observed_;
  return o;
}

}  // namespace pray
