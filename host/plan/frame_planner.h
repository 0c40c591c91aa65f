// host/plan/frame_planner.h — decomposition and distribution of a frame,
// and what the frame taught us for the next one (sections 4.1, 5.3).
// Owns: the frame-to-frame state of the master: the previous quadtree and
// the per-pixel cost estimate; the choice of tiles (adaptive quadtree with
// critical value adjustment, or regular N x N) and of their assignment to
// all devices (Makespan/LPT with optional device weights, or random); the
// balance statistics computed from the measured costs: estimate error,
// Table 5.4's tile cost spread against a regular 32 x 32 division, and the
// load imbalance that P virtual devices would have.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "schedule/schedule.h"
#include "tiling/cost_map.h"
#include "tiling/quadtree.h"
#include "tiling/tile.h"
#include "view/camera.h"

namespace pray {

struct PlannerOptions {
  bool adaptive = true;
  int regular_n = 32;  // regular:N
  double p = 2.9;      // eq. (4.9)
  Assignment assignment = Assignment::Makespan;
  uint64_t seed = 1;
  CostMeasure measure = CostMeasure::Steps;
  int min_side = 4;  // smallest tile side of the quadtree
  // The adjustment stops splitting once Makespan on the estimated tile costs
  // leaves at most this imbalance (eq. 4.10) over the devices (and the
  // virtual devices): the fewest tiles that balance.  The measured imbalance
  // adds the estimate's error.
  double balance_target = 0.01;
  // ... and not before the tree has this many leaves a balanced device (the
  // estimate's errors, spatially correlated, average out over a device's
  // tiles: few large tiles balance the estimate, not the frame), nor after
  // it has the most (each tile costs a work-group's padding, a span, a
  // schedule entry; at most 16 a device, as docs/algorithms.md explains).
  int fewest_tiles_per_device = 14;
  int most_tiles_per_device = 16;
  // The estimate follows the camera (plan/estimate_warp.h), with this many
  // points along each ray; 0: the last frame's costs where they were.
  int warp_points = 4;
  // ... when this many devices or more are balanced: with fewer the last
  // frame's costs balance them about as well, and the warp's own time would
  // weigh on the frame (docs/benchmarks/balance/NOTES.md).
  int warp_from_devices = 4;
  int virtual_devices = 0;  // > 0: also report the imbalance of P devices
  // Frames from the costs an estimate is made of to the frame it plans: 1,
  // the last frame's; 2 when the next frame is planned before this one is
  // observed (--pipeline: the leaders start frame k+1 while the master
  // still merges frame k), the costs of the frame before, warped two frames.
  int lag = 1;

  // Whether frames with `devices` devices are planned with the warp (the
  // frame loop then measures the entry depths it needs).
  bool warps(int devices) const {
    return warp_points > 0 && std::max(devices, virtual_devices) >= std::max(2, warp_from_devices);
  }
};

struct FramePlan {
  std::vector<Tile> tiles;
  std::vector<double> costs;                     // estimated cost of each tile
  std::vector<std::vector<int>> assignment;      // tiles of each device (all ranks)
  const Decomposition* decomposition = nullptr;  // when adaptive
  SubQuadtree quadtree;  // the whole tree as a sub-quadtree of every tile (when adaptive)
  std::optional<double> critical_w;
  std::optional<int> quadtree_height;
  int rounds = 0;  // rounds of the literal critical-value loop this plan stands for
  double decomposition_ms = 0, distribution_ms = 0;  // decomposition: with the warp
};

// What a rendered frame measured, per pixel, as the planner reads it (views
// of the frame buffers' arrays, render/frame.h; width x height each).
struct MeasuredFrame {
  int width = 0, height = 0;
  const uint32_t* steps = nullptr;  // tetrahedron steps of the pixel's ray
  const float* path = nullptr;      // world length of the ray inside the mesh
  const uint8_t* status = nullptr;  // PRAY_RAY_* bits (shared/types.h)
  // For the warped estimate: the camera of the frame and the depth at which
  // each pixel's ray entered (NaN where unknown); null: not warped.
  const Camera* camera = nullptr;
  const float* entry_depth = nullptr;
  // and, for rays that came back into the mesh, the depth of their last
  // entry (NaN: one span) and the path walked before it (RayPaths)
  const float* last_depth = nullptr;
  const float* path_before_last = nullptr;
};

struct FrameObservation {
  std::optional<double> estimate_error;
  std::optional<double> tile_cost_stddev_vs_regular32;
  std::optional<double> virtual_load_imbalance;
  std::vector<double> measured_costs;  // actual cost of each tile of the plan
  // With virtual devices: each one's measured cost and the pixels with a ray
  // in its tiles (what its sub-image message would carry).
  std::vector<double> virtual_loads;
  std::vector<int64_t> virtual_pixels;
};

class FramePlanner {
 public:
  explicit FramePlanner(const PlannerOptions& options) : options_(options) {}

  // Tiles and their assignment to `devices` devices with relative speeds
  // `weights` (empty: equal).  With `camera` (the frame's), the estimate is
  // the last frame's costs warped to it; with `newly_seen` too, called when
  // it warps (the pixels whose rays will enter the mesh, and of those the
  // ones entering by faces the last frame's camera did not see:
  // render/projection.h's visible_pixels, which needs the mesh), the others
  // cost nothing and the newly seen take their neighbours' cost
  // (estimate_warp.h).  Its time counts as the decomposition's.
  using NewlySeen = std::function<void(const Camera& last, const Camera& now,
                                       std::vector<uint8_t>& out, std::vector<float>& fresh_path)>;
  const FramePlan& plan(int width, int height, int devices, const std::vector<double>& weights,
                        const Camera* camera = nullptr, const NewlySeen& newly_seen = {});

  // The plan stays valid until the frame after next is planned: with
  // options().lag 2, frames are planned one ahead of their observation (at
  // most two planned and not observed; a third plan throws logic_error).

  // After rendering: the frame's per-pixel costs become the next estimate.
  // `pixels_per_unit` converts path lengths to pixel units (--cost path).
  // Frames are observed in the order they were planned.
  FrameObservation observe(const MeasuredFrame& frame, double pixels_per_unit);

  const PlannerOptions& options() const { return options_; }

 private:
  // A plan and what it was made of, until its frame is observed.
  struct Slot {
    FramePlan plan;
    std::unique_ptr<Decomposition> decomposition;
    CostMap estimate;               // the estimate warped to its camera (or copied, lag 2)
    const CostMap* used = nullptr;  // the estimate it was planned with
    int frame = 0;                  // the frame it plans (the random assignment's seed)
  };
  Slot slots_[2];  // frame f's in slots_[f % 2]
  int planned_ = 0, observed_ = 0;
  PlannerOptions options_;
  CostMap estimate_;  // raw per-pixel cost of the last frame observed
  CostMap spare_;     // the one before: storage for the next observation
  // what the warp needs of the last frame observed
  std::vector<float> depth_, path_, last_depth_, path_before_last_;
  std::vector<uint8_t> newly_seen_;  // plan()'s, kept between frames
  std::vector<float> fresh_path_;    // and the newly seen rays' paths
  std::vector<uint8_t> status_;      // the last frame's ray status (the warp's stopped rays)
  Camera camera_;
  bool have_camera_ = false;
  std::vector<double> scratch_;
  int initial_leaves_ = 1;  // leaves of the first frame's full tree (W0 of eq. 4.1)
};

// Mean-normalised standard deviation (coefficient of variation) of values.
double coefficient_of_variation(const std::vector<double>& values);

}  // namespace pray
