#include "plan/frame_planner.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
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

const FramePlan& FramePlanner::plan(int width, int height, int devices,
                                    const std::vector<double>& weights, const Camera* camera,
                                    const NewlySeen& newly_seen) {
  if (planned_ - observed_ >= std::clamp(options_.lag, 1, 2))
    throw std::logic_error("FramePlanner: frame " + std::to_string(planned_) +
                           " planned before frame " + std::to_string(observed_) + " was observed");
  Slot& slot = slots_[planned_ % 2];
  // the tree of the frame before, which Rule 1 adjusts (still in flight with lag 2)
  const std::unique_ptr<Decomposition>& previous = slots_[(planned_ + 1) % 2].decomposition;
  slot.frame = planned_;
  const bool have_estimate =
      !estimate_.empty() && estimate_.width() == width && estimate_.height() == height;
  auto t0 = Clock::now();
  slot.used = nullptr;
  if (have_estimate && options_.warps(devices) && camera && have_camera_ &&
      camera->width == width && camera->height == height) {
    const RayPaths rays{
        depth_.data(), path_.data(), last_depth_.empty() ? nullptr : last_depth_.data(),
        path_before_last_.empty() ? nullptr : path_before_last_.data(), status_.data()};
    if (newly_seen) newly_seen(camera_, *camera, newly_seen_, fresh_path_);
    const bool raster = newly_seen && newly_seen_.size() == size_t(width) * size_t(height);
    warp_costs(estimate_.values(), rays, camera_, *camera, options_.warp_points, scratch_,
               raster ? newly_seen_.data() : nullptr,
               raster && fresh_path_.size() == newly_seen_.size() ? fresh_path_.data() : nullptr);
    slot.estimate.refill(width, height, [&](size_t i) { return scratch_[i]; });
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
  FramePlan p;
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
      decomposition = std::make_unique<Decomposition>(first_decomposition(
          width, height, balanced_devices, 1, options_.min_side, kFirstTilesPerDevice));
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

FrameObservation FramePlanner::observe(const MeasuredFrame& frame, double pixels_per_unit) {
  if (observed_ >= planned_)
    throw std::logic_error("FramePlanner: frame " + std::to_string(observed_) +
                           " observed before it was planned");
  const Slot& slot = slots_[observed_ % 2];
  const FramePlan& plan = slot.plan;
  const int w = frame.width, h = frame.height;
  CostMap& actual = spare_;  // last frame's storage, refilled
  if (options_.measure == CostMeasure::Steps)
    actual.refill(w, h, [&](size_t i) { return double(frame.steps[i]); });
  else
    actual.refill(w, h, [&](size_t i) { return double(frame.path[i]) * pixels_per_unit; });
  FrameObservation o;
  if (slot.used) {
    const double err = estimate_error(*slot.used, actual);
    if (err >= 0) o.estimate_error = err;
  }

  const CostModel measured{&actual, kBasePixelCost};
  o.measured_costs = tile_costs(plan.tiles, measured);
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
    for (const auto& list : virtual_assignment) {
      int64_t busy = 0;
      for (const int t : list) {
        const Tile& r = plan.tiles[size_t(t)];
        for (int y = r.y0; y < r.y1; ++y)
          for (int x = r.x0; x < r.x1; ++x)
            busy += (frame.status[size_t(y) * size_t(w) + size_t(x)] & PRAY_RAY_ENTERED) != 0;
      }
      o.virtual_pixels.push_back(busy);
    }
  }
  std::swap(estimate_, spare_);
  have_camera_ = frame.camera && frame.path;
  if (have_camera_) {
    camera_ = *frame.camera;
    path_.assign(frame.path, frame.path + size_t(w) * size_t(h));
    if (frame.status)
      status_.assign(frame.status, frame.status + size_t(w) * size_t(h));
    else
      status_.assign(size_t(w) * size_t(h), 0);
    if (frame.entry_depth)
      depth_.assign(frame.entry_depth, frame.entry_depth + size_t(w) * size_t(h));
    else
      depth_.assign(size_t(w) * size_t(h), std::numeric_limits<float>::quiet_NaN());
    if (frame.last_depth && frame.path_before_last) {
      last_depth_.assign(frame.last_depth, frame.last_depth + size_t(w) * size_t(h));
      path_before_last_.assign(frame.path_before_last,
                               frame.path_before_last + size_t(w) * size_t(h));
    } else {
      last_depth_.clear();
      path_before_last_.clear();
    }
  }
  ++observed_;
  return o;
}

}  // namespace pray
