// host/tiling/quadtree.h — the adaptive tile decomposition of section 4.1.1.
// Owns: the quadtree over the screen (Figure 4.4, children counter-clockwise
// from the lower left), its costs from a per-pixel estimate, the split/join
// rearrangement that enforces Rule 1 for a limit W, the critical value
// adjustment of Aguilar (eqs. 4.1-4.9), and the sub-quadtree of one device
// (Figure 4.9).  Knows costs and rectangles, never meshes or backends.
//
// Rule 1: given W, no internal node costs less than W and no leaf more than
// W.  The adjustment starts at W0 = mean leaf cost (eq. 4.1) and lowers W by
// 1 until the discrete density of work displacement
//     dD_j = W_j 4^h_j / ((dg_j + 1)(W_j + 1))                (eq. 4.7 x A_image)
// grows by at least p from one round to the next (eq. 4.9).  Lowering W only
// ever splits leaves, and while the tree does not change dD_j / dD_{j-1} =
// f(W_j) / f(W_j + 1) < 1 with f(W) = W / (W + 1), so the test can only fire
// at a round where the tree changes.  adapt() therefore jumps from one such
// round to the next (the largest splittable leaf cost decides it) and
// returns exactly the W and the tree of the literal one-by-one loop
// (literal_critical_value() is that loop, kept for the tests), in
// O(n log n) instead of W0 rounds.
#pragma once

#include <climits>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "tiling/cost_map.h"
#include "tiling/tile.h"

namespace pray {

struct QuadNode {
  Tile rect;
  int depth = 0;
  int child[4] = {-1, -1, -1, -1};  // lower-left, lower-right, upper-right, upper-left
  double cost = 0;
  bool leaf() const { return child[0] < 0; }
};

// Cost of a rectangle: the estimate's sum plus a per-pixel base cost (ray
// set-up and projection, in the estimate's units).
struct CostModel {
  const CostMap* map = nullptr;  // null: every pixel costs `base` (first frame)
  double base = 1.0;
  double cost(const Tile& t) const {
    return (map ? map->tile_cost(t) : 0.0) + base * double(t.pixels());
  }
};

class Quadtree {
 public:
  Quadtree() = default;
  // Full tree of the given depth (4^depth leaves), limited by min_side.
  static Quadtree full(int width, int height, int depth, int min_side = 4);

  int root() const { return 0; }
  const QuadNode& node(int i) const { return nodes_[size_t(i)]; }
  size_t node_count() const { return nodes_.size(); }
  bool splittable(int i) const;

  // Leaves left to right (DFS, children in Figure 4.4 order).
  std::vector<int> leaves() const;
  int height() const;                   // depth of the deepest leaf (g_last)
  int generational_difference() const;  // g_last - g_first (eq. 4.5)

  // Recomputes every node's cost from the model.
  void update_costs(const CostModel& model);
  // One rearrangement for limit W (Rule 1): split leaves costing more than
  // W (children costed from the model), join internal nodes costing less;
  // nodes costing exactly W are left as they are.
  void rearrange(double w, const CostModel& model);
  // Splits every leaf costing more than w, recursively.  Returns the count.
  int split_above(double w, const CostModel& model);
  // Joins nodes whose four children are leaves, the cheapest first, until
  // the tree has at most max_leaves leaves (or is the root alone).  Returns
  // the joins.
  int join_cheapest(int64_t max_leaves);

  // Splits leaf i into its four quadrants, costed from the model.
  void split_leaf(int i, const CostModel& model);

  int min_side() const { return min_side_; }

 private:
  void compact();  // drops nodes no longer reachable
  std::vector<QuadNode> nodes_;
  int min_side_ = 4;
};

// eq. (4.7) without the image area (it cancels in eq. 4.9).
double density_displacement(double w, int height, int generational_difference);

struct Decomposition {
  Quadtree tree;
  std::vector<int> leaf_node;  // node of each tile
  std::vector<Tile> tiles;     // the leaves
  std::vector<double> costs;   // estimated cost of each tile
  double critical_w = -1;      // < 0: no adjustment (first frame)
  int rounds = 0;              // rounds j of the literal loop this stands for
};

// Whether a tree's leaves, as tiles, are enough to balance the devices
// (plan/ answers it with the schedule's LPT; tiling does not know devices).
// Asked with the leaves' estimated costs.
using BalanceTest = std::function<bool(const std::vector<double>& leaf_costs)>;

// Section 4.1.1 for one frame: the previous frame's tree re-costed with the
// new estimate, then the critical value adjustment with parameter p.
// W0 (eq. 4.1) is the mean leaf cost of the *initial* quadtree, `leaves0`
// leaves: taking the mean over the previous frame's leaves instead deepens
// the tree every frame (each critical tree has smaller leaves, so a smaller
// W0, so a deeper next tree) until every tile is minimal — see
// docs/algorithms.md.  With `balanced`, the adjustment stops at the first
// round whose tree the test accepts instead of where eq. (4.9) fires ("as
// few areas as possible": lowering W further only adds tiles; eq. 4.9 alone
// splits on to the minimum tile or stops before the devices balance).
// The tree never has more than max_leaves leaves: a round that would pass
// it splits its dearest leaves up to it and ends the adjustment.
Decomposition adapt(const Quadtree& previous, const CostModel& model, double p, int leaves0,
                    const BalanceTest& balanced = {}, int max_leaves = INT_MAX);
// First frame: a full tree with at least `tiles_per_device` leaves per
// device (and depth >= min_depth), all costs 1.
Decomposition first_decomposition(int width, int height, int devices, int min_depth = 4,
                                  int min_side = 4, int tiles_per_device = 16);

// The literal loop of section 4.1.1 (W decremented by 1, `balanced` asked
// every round), for tests on small trees.  Returns W_critical and leaves the
// tree in its final state.
double literal_critical_value(Quadtree& tree, const CostModel& model, double p, int leaves0,
                              int64_t max_rounds = 1 << 22, const BalanceTest& balanced = {});

// Figure 4.9: the part of the tree holding one device's leaves.
struct SubQuadtree {
  struct Node {
    Tile rect;
    int child[4] = {-1, -1, -1, -1};
    int tile = -1;  // tile index for a leaf of this device
  };
  std::vector<Node> nodes;  // nodes[0] is the root (empty: device has no tiles)
};
SubQuadtree sub_quadtree(const Decomposition& d, const std::vector<int>& device_tiles);
// The part of a sub-quadtree holding the given tiles (a rank's tree -> one
// of its devices' trees).
SubQuadtree restrict_quadtree(const SubQuadtree& tree, const std::vector<int>& tiles);

}  // namespace pray
