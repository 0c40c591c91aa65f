#include "plan/frame_planner.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "schedule/schedule.h"
#include "shared/types.h"
#include "tiling/regular.h"
#include "util/timer.h"

namespace pray {
namespace {

// The per-pixel base cost of the estimate (ray set-up, projection): one
// step's worth, so that empty regions still weigh their pixels.
constexpr double kBasePixelCost = 1.0;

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
                                    const std::vector<double>& weights) {
  const bool have_estimate =
      !estimate_.empty() && estimate_.width() == width && estimate_.height() == height;
  const CostModel model{have_estimate ? &estimate_ : nullptr, kBasePixelCost};
  FramePlan p;
  auto t0 = Clock::now();
  if (options_.adaptive) {
    const bool same_screen = decomposition_ && decomposition_->tree.node_count() > 0 &&
                             decomposition_->tree.node(0).rect.x1 == width &&
                             decomposition_->tree.node(0).rect.y1 == height;
    if (have_estimate && same_screen) {
      decomposition_ = std::make_unique<Decomposition>(
          adapt(decomposition_->tree, model, options_.p, initial_leaves_));
      p.critical_w = decomposition_->critical_w;
    } else {  // first frame: full tree, all costs 1, at least one tile per device
      decomposition_ = std::make_unique<Decomposition>(first_decomposition(
          width, height, std::max(devices, options_.virtual_devices), 4, options_.min_side));
      initial_leaves_ = int(decomposition_->tiles.size());
    }
    p.tiles = decomposition_->tiles;
    p.costs = decomposition_->costs;
    p.decomposition = decomposition_.get();
    std::vector<int> all(p.tiles.size());
    std::iota(all.begin(), all.end(), 0);
    p.quadtree = sub_quadtree(*decomposition_, all);
    p.quadtree_height = decomposition_->tree.height();
    p.rounds = decomposition_->rounds;
  } else {
    p.tiles = regular_tiles(width, height, options_.regular_n);
    p.costs = tile_costs(p.tiles, model);
  }
  p.decomposition_ms = ms_since(t0);

  t0 = Clock::now();
  p.assignment = options_.assignment == Assignment::Random
                     ? assign_random(p.tiles.size(), devices, options_.seed + uint64_t(frames_))
                     : assign_makespan(p.costs, devices, weights);
  p.distribution_ms = ms_since(t0);
  plan_ = std::move(p);
  return plan_;
}

FrameObservation FramePlanner::observe(const MeasuredFrame& frame, double pixels_per_unit) {
  const int w = frame.width, h = frame.height;
  CostMap& actual = spare_;  // last frame's storage, refilled
  if (options_.measure == CostMeasure::Steps)
    actual.refill(w, h, [&](size_t i) { return double(frame.steps[i]); });
  else
    actual.refill(w, h, [&](size_t i) { return double(frame.path[i]) * pixels_per_unit; });
  FrameObservation o;
  const double err = estimate_error(estimate_, actual);
  if (err >= 0) o.estimate_error = err;

  const CostModel measured{&actual, kBasePixelCost};
  o.measured_costs = tile_costs(plan_.tiles, measured);
  const double cv_regular = coefficient_of_variation(tile_costs(regular_tiles(w, h, 32), measured));
  if (cv_regular > 0)
    o.tile_cost_stddev_vs_regular32 = coefficient_of_variation(o.measured_costs) / cv_regular;

  if (options_.virtual_devices > 0) {
    // The same policy on P simulated devices, judged by the measured costs.
    const auto virtual_assignment =
        options_.assignment == Assignment::Random
            ? assign_random(plan_.tiles.size(), options_.virtual_devices,
                            options_.seed + uint64_t(frames_))
            : assign_makespan(plan_.costs, options_.virtual_devices);
    o.virtual_loads = device_loads(virtual_assignment, o.measured_costs);
    o.virtual_load_imbalance = load_imbalance(o.virtual_loads);
    for (const auto& list : virtual_assignment) {
      int64_t busy = 0;
      for (const int t : list) {
        const Tile& r = plan_.tiles[size_t(t)];
        for (int y = r.y0; y < r.y1; ++y)
          for (int x = r.x0; x < r.x1; ++x)
            busy += (frame.status[size_t(y) * size_t(w) + size_t(x)] & PRAY_RAY_ENTERED) != 0;
      }
      o.virtual_pixels.push_back(busy);
    }
  }
  std::swap(estimate_, spare_);
  ++frames_;
  return o;
}

}  // namespace pray
