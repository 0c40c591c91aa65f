// host/plan/frame_planner.h — decomposition and distribution of a frame,
// and what the frame taught us for the next one (sections 4.1, 5.3).
// Owns: the frame-to-frame state of the master: the previous quadtree and
// the cost estimate on a grid of cells (the quadtree's grain: planning grows
// with cells and tiles, not pixels); the choice of tiles (adaptive quadtree with
// critical value adjustment, or regular N x N) and of their assignment to
// all devices (Makespan/LPT with optional device weights, or random); the
// balance statistics computed from the measured costs: estimate error,
// Table 5.4's tile cost spread against a regular 32 x 32 division, and the
// load imbalance that P virtual devices would have.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <vector>

#include "mesh/mesh.h"
#include "plan/cell_frame.h"
#include "schedule/schedule.h"
#include "screen/visibility.h"
#include "tiling/cell_grid.h"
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
  int min_side = 4;  // smallest tile side of the quadtree (and at least a cell's)
  // The estimate's cells (cell_grid()): 1/cells_per_leaf_side of the side
  // of the leaves of a full tree with the most tiles the devices may get
  // (most_tiles_per_device each), a power of two times min_cell_side, at
  // most max_cell_side.  Coarser cells would cost the warp its accuracy
  // (a cell's rays move as their mean ray; docs/benchmarks/cluster/NOTES.md).
  int min_cell_side = 2;
  int max_cell_side = 32;
  int cells_per_leaf_side = 8;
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
  // frames' cells then carry what it needs: CellFrame's warp inputs).
  bool warps(int devices) const {
    return warp_points > 0 && std::max(devices, virtual_devices) >= std::max(2, warp_from_devices);
  }
  // The estimate's cells for a width x height frame on `devices` devices.
  CellGrid cell_grid(int width, int height, int devices) const;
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
  double visibility_ms = 0, warp_ms = 0;             // the decomposition's parts
  bool visibility_prepared = false;                  // taken from prepare()
  // What the frame's renderers measure for the next estimate: the cells
  // (CellFrame::reset's grid, warp inputs and cost measure).
  CellGrid cells;
  bool warp_inputs = false, path_cost = false;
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
  // the last frame's cells warped to it; with `mesh` too (what the frame
  // walks), the cells no ray will enter cost nothing and those only newly
  // seen faces cover take their neighbours' cost (screen/visibility.h,
  // estimate_warp.h).  Its time counts as the decomposition's.
  const FramePlan& plan(int width, int height, int devices, const std::vector<double>& weights,
                        const Camera* camera = nullptr, const TetMesh* mesh = nullptr);

  // Starts working out, on a thread of its own, what the next plan's warp
  // needs of the screen (screen/visibility.h: the cells `to` will cover, and
  // which of them newly seen faces cover, seen from `from`), so that the
  // frame being rendered meanwhile hides it: it depends on the cameras and
  // the mesh only, not on the frame's costs.  The next plan() takes it when
  // its own cameras and mesh are these (`from`: the camera of the frame its
  // estimate comes from), else works it out itself.  `mesh` must live until
  // then.  Two may wait to be taken; a third drops the oldest.
  void prepare(const Camera& from, const Camera& to, const TetMesh* mesh, int width, int height,
               int devices);

  // The plan stays valid until the frame after next is planned: with
  // options().lag 2, frames are planned one ahead of their observation (at
  // most two planned and not observed; a third plan throws logic_error).

  // After rendering: the frame's cells (on the grid its plan asked for)
  // become the next estimate; `frame` keeps the storage of an older one.
  // Frames are observed in the order they were planned.
  FrameObservation observe(CellFrame& frame);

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
  CostMap estimate_;  // cost of each cell of the last frame observed
  CostMap spare_;     // the one before: storage for the next observation
  CostMap rays_;      // rays of each cell of the frame being observed
  CellFrame last_;    // the last frame observed (what the warp moves)
  bool have_last_ = false;
  CellVisibility visible_;  // plan()'s, kept between frames
  struct Prepared {         // prepare()'s work, in flight or done
    Camera from, to;
    const TetMesh* mesh = nullptr;
    CellGrid grid;
    CellVisibility visible;
    std::future<void> done;  // last: destroyed (joined) first
  };
  // At most two, oldest first: with --pipeline the next serial plan's and
  // the first plan ahead's.
  static constexpr size_t kMostPrepared = 2;
  std::vector<std::unique_ptr<Prepared>> prepared_;
  std::vector<double> scratch_;
  int initial_leaves_ = 1;  // leaves of the first frame's full tree (W0 of eq. 4.1)
};

// Mean-normalised standard deviation (coefficient of variation) of values.
double coefficient_of_variation(const std::vector<double>& values);

}  // namespace pray
