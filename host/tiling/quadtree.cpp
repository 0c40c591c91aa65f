#include "tiling/quadtree.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>

namespace pray {

Quadtree Quadtree::full(int width, int height, int depth, int min_side) {
  Quadtree q;
  q.min_side_ = std::max(1, min_side);
  QuadNode root;
  root.rect = Tile{0, 0, width, height};
  q.nodes_.push_back(root);
  const CostModel unit{nullptr, 1.0};
  for (int d = 0; d < depth; ++d) {
    const size_t n = q.nodes_.size();
    for (size_t i = 0; i < n; ++i)
      if (q.nodes_[i].leaf() && q.nodes_[i].depth == d && q.splittable(int(i)))
        q.split_leaf(int(i), unit);
  }
  q.update_costs(unit);
  return q;
}

bool Quadtree::splittable(int i) const {
  const Tile& r = nodes_[size_t(i)].rect;
  return r.width() >= 2 * min_side_ && r.height() >= 2 * min_side_;
}

void Quadtree::split_leaf(int i, const CostModel& model) {
  const Tile r = nodes_[size_t(i)].rect;
  const int xm = (r.x0 + r.x1) / 2, ym = (r.y0 + r.y1) / 2;
  // Counter-clockwise from the lower left (rows grow downwards).
  const Tile quads[4] = {
      {r.x0, ym, xm, r.y1}, {xm, ym, r.x1, r.y1}, {xm, r.y0, r.x1, ym}, {r.x0, r.y0, xm, ym}};
  for (int k = 0; k < 4; ++k) {
    QuadNode c;
    c.rect = quads[k];
    c.depth = nodes_[size_t(i)].depth + 1;
    c.cost = model.cost(c.rect);
    nodes_[size_t(i)].child[k] = int(nodes_.size());
    nodes_.push_back(c);
  }
}

std::vector<int> Quadtree::leaves() const {
  std::vector<int> out, stack{0};
  if (nodes_.empty()) return out;
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    const QuadNode& n = nodes_[size_t(i)];
    if (n.leaf()) {
      out.push_back(i);
    } else {
      for (int k = 3; k >= 0; --k) stack.push_back(n.child[k]);
    }
  }
  return out;
}

int Quadtree::height() const {
  int h = 0;
  for (int i : leaves()) h = std::max(h, nodes_[size_t(i)].depth);
  return h;
}

int Quadtree::generational_difference() const {
  int lo = 1 << 30, hi = 0;
  for (int i : leaves()) {
    lo = std::min(lo, nodes_[size_t(i)].depth);
    hi = std::max(hi, nodes_[size_t(i)].depth);
  }
  return hi - lo;
}

void Quadtree::update_costs(const CostModel& model) {
  for (auto& n : nodes_) n.cost = model.cost(n.rect);
}

void Quadtree::rearrange(double w, const CostModel& model) {
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    QuadNode& n = nodes_[size_t(i)];
    if (n.leaf()) {
      if (n.cost > w && splittable(i)) {
        split_leaf(i, model);
        for (int k = 0; k < 4; ++k) stack.push_back(nodes_[size_t(i)].child[k]);
      }
    } else if (n.cost < w) {
      for (int& c : n.child) c = -1;  // join: the sub-quadtrees go away
    } else {
      for (int k = 0; k < 4; ++k) stack.push_back(n.child[k]);
    }
  }
  compact();
}

int Quadtree::join_cheapest(int64_t max_leaves) {
  int64_t leaves = 0;
  std::vector<int> parent(nodes_.size(), -1);
  for (size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i].leaf()) ++leaves;
    for (const int c : nodes_[i].child)
      if (c >= 0) parent[size_t(c)] = int(i);
  }
  if (leaves <= max_leaves) return 0;
  const auto joinable = [&](int i) {
    const QuadNode& n = nodes_[size_t(i)];
    if (n.leaf()) return false;
    for (const int c : n.child)
      if (!nodes_[size_t(c)].leaf()) return false;
    return true;
  };
  using Entry = std::pair<double, int>;  // cost, node: the cheapest on top
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> heap;
  for (size_t i = 0; i < nodes_.size(); ++i)
    if (joinable(int(i))) heap.push({nodes_[i].cost, int(i)});
  int joins = 0;
  while (leaves > max_leaves && !heap.empty()) {
    const int i = heap.top().second;
    heap.pop();
    for (int& c : nodes_[size_t(i)].child) c = -1;
    leaves -= 3;
    ++joins;
    const int up = parent[size_t(i)];
    if (up >= 0 && joinable(up)) heap.push({nodes_[size_t(up)].cost, up});
  }
  compact();
  return joins;
}

int Quadtree::split_above(double w, const CostModel& model) {
  int splits = 0;
  std::vector<int> stack;
  for (int i : leaves()) stack.push_back(i);
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    if (nodes_[size_t(i)].cost > w && splittable(i)) {
      split_leaf(i, model);
      ++splits;
      for (int k = 0; k < 4; ++k) stack.push_back(nodes_[size_t(i)].child[k]);
    }
  }
  return splits;
}

void Quadtree::compact() {
  std::vector<QuadNode> kept;
  kept.reserve(nodes_.size());
  // Breadth-first copy from the root keeps parents before children.
  kept.push_back(nodes_[0]);
  std::vector<int> remap_old{0};
  for (size_t head = 0; head < kept.size(); ++head) {
    const int old = remap_old[head];
    for (int k = 0; k < 4; ++k) {
      const int c = nodes_[size_t(old)].child[k];
      if (c < 0) break;
      kept[head].child[k] = int(kept.size());
      kept.push_back(nodes_[size_t(c)]);
      remap_old.push_back(c);
    }
  }
  nodes_.swap(kept);
}

double density_displacement(double w, int height, int dg) {
  return w * std::ldexp(1.0, 2 * height) / ((dg + 1) * (w + 1));
}

namespace {

Decomposition finish(Quadtree tree) {
  Decomposition d;
  d.leaf_node = tree.leaves();
  for (int i : d.leaf_node) {
    d.tiles.push_back(tree.node(i).rect);
    d.costs.push_back(tree.node(i).cost);
  }
  d.tree = std::move(tree);
  return d;
}

// Leaf depth histogram: height and generational difference in O(depth).
struct DepthCounts {
  std::vector<int> count;
  void add(int depth, int n) {
    if (size_t(depth) >= count.size()) count.resize(size_t(depth) + 1, 0);
    count[size_t(depth)] += n;
  }
  int height() const {
    for (size_t d = count.size(); d-- > 0;)
      if (count[d] > 0) return int(d);
    return 0;
  }
  int first() const {
    for (size_t d = 0; d < count.size(); ++d)
      if (count[d] > 0) return int(d);
    return 0;
  }
};

}  // namespace

Decomposition first_decomposition(int width, int height, int devices, int min_depth, int min_side,
                                  int tiles_per_device) {
  // At least one tile per device (4.1.1); a few more give Makespan room on a
  // first frame that has no estimate.
  int depth = min_depth;
  while ((int64_t(1) << (2 * depth)) < int64_t(tiles_per_device) * int64_t(devices) && depth < 12)
    ++depth;
  return finish(Quadtree::full(width, height, depth, min_side));
}

namespace {

std::vector<double> leaf_costs(const Quadtree& tree) {
  std::vector<double> c;
  for (const int i : tree.leaves()) c.push_back(tree.node(i).cost);
  return c;
}

}  // namespace

Decomposition adapt(const Quadtree& previous, const CostModel& model, double p, int leaves0,
                    const BalanceTest& balanced, int max_leaves) {
  Quadtree tree = previous;
  tree.update_costs(model);
  const double w0 = tree.node(0).cost / double(std::max(1, leaves0));  // eq. (4.1)
  tree.rearrange(w0, model);
  // Rule 1 joins only nodes cheaper than W0: the last tree's deeper nodes
  // may keep it over the cap, which the cheapest joins bring it back to.
  tree.join_cheapest(max_leaves);
  const auto accepted = [&] { return balanced && balanced(leaf_costs(tree)); };

  // Splittable leaves by cost (max first) and the leaf depth histogram.
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry> heap;
  DepthCounts depths;
  int64_t leaves = 0;
  for (int i : tree.leaves()) {
    depths.add(tree.node(i).depth, 1);
    ++leaves;
    if (tree.splittable(i)) heap.push({tree.node(i).cost, i});
  }
  auto displacement = [&](double w) {
    return density_displacement(w, depths.height(), depths.height() - depths.first());
  };

  // When the loop bottoms out (no leaf left to split, or W would reach 0)
  // the literal loop runs on to the last positive W without changes.
  const int64_t last_round = int64_t(std::ceil(w0)) - 1;
  int64_t j = 0;
  double w = w0;
  bool found = accepted();
  while (!found && !heap.empty()) {
    const double c_max = heap.top().first;
    // The next round that changes the tree: first j* > j with w0 - j* < c_max.
    const int64_t jstar = std::max<int64_t>(j + 1, int64_t(std::floor(w0 - c_max)) + 1);
    const double wstar = w0 - double(jstar);
    if (!(wstar > 0)) break;
    const double before = displacement(wstar + 1);  // dD_{j*-1}: same tree as now
    // Split, recursively, everything above wstar, dearest first: a round
    // cut short by max_leaves has split its dearest leaves.
    bool full = false;
    while (!heap.empty() && heap.top().first > wstar) {
      if (leaves + 3 > max_leaves) {
        full = true;
        break;
      }
      const int n = heap.top().second;
      heap.pop();
      const int depth = tree.node(n).depth;
      tree.split_leaf(n, model);
      leaves += 3;
      depths.add(depth, -1);
      depths.add(depth + 1, 4);
      for (int k = 0; k < 4; ++k) {
        const int c = tree.node(n).child[k];
        if (tree.splittable(c)) heap.push({tree.node(c).cost, c});
      }
    }
    j = jstar;
    w = wstar;
    if (full) {
      found = true;
      break;
    }
    // eq. (4.9), or with a balance test: the first tree that balances
    if (balanced ? accepted() : displacement(wstar) >= p * before) {
      found = true;
      break;
    }
  }
  if (!found && last_round > j) {
    j = last_round;
    w = w0 - double(last_round);
  }
  Decomposition d = finish(std::move(tree));
  d.critical_w = w;
  d.rounds = int(std::min<int64_t>(j, INT32_MAX));
  return d;
}

double literal_critical_value(Quadtree& tree, const CostModel& model, double p, int leaves0,
                              int64_t max_rounds, const BalanceTest& balanced) {
  tree.update_costs(model);
  double w = tree.node(0).cost / double(std::max(1, leaves0));
  tree.rearrange(w, model);
  if (balanced && balanced(leaf_costs(tree))) return w;
  double prev = density_displacement(w, tree.height(), tree.generational_difference());
  for (int64_t j = 1; j < max_rounds; ++j) {
    const double next_w = w - 1;
    if (!(next_w > 0)) break;
    Quadtree trial = tree;
    trial.rearrange(next_w, model);
    const double now =
        density_displacement(next_w, trial.height(), trial.generational_difference());
    tree = std::move(trial);
    w = next_w;
    // eq. (4.9), or with a balance test: the first tree that balances
    if (balanced ? balanced(leaf_costs(tree)) : now >= p * prev) break;
    prev = now;
  }
  return w;
}

namespace {

// The part of a tree (nodes stored parents first: compact() and split() both
// append children after their parent) that holds the tiles tile_of(i) >= 0
// names: a reverse sweep marks the nodes with a kept tile below them, then
// the marked nodes are copied root first.  node_at(i) has .rect and .child[4].
template <class NodeAt, class TileOf>
SubQuadtree kept_subtree(size_t count, NodeAt&& node_at, TileOf&& tile_of) {
  SubQuadtree s;
  std::vector<char> keep(count, 0);
  for (size_t i = count; i-- > 0;) {
    keep[i] = tile_of(int(i)) >= 0;
    for (const int c : node_at(int(i)).child) keep[i] = keep[i] || (c >= 0 && keep[size_t(c)]);
  }
  if (count == 0 || !keep[0]) return s;
  std::vector<std::pair<int, int>> stack{{0, 0}};
  s.nodes.push_back({});
  while (!stack.empty()) {
    const auto [old, slot] = stack.back();
    stack.pop_back();
    const auto& n = node_at(old);
    s.nodes[size_t(slot)].rect = n.rect;
    s.nodes[size_t(slot)].tile = tile_of(old);
    for (int k = 0; k < 4; ++k) {
      const int c = n.child[k];
      if (c < 0 || !keep[size_t(c)]) continue;
      const int cs = int(s.nodes.size());
      s.nodes[size_t(slot)].child[k] = cs;
      s.nodes.push_back({});
      stack.push_back({c, cs});
    }
  }
  return s;
}

}  // namespace

SubQuadtree sub_quadtree(const Decomposition& d, const std::vector<int>& device_tiles) {
  if (device_tiles.empty() || d.tree.node_count() == 0) return {};
  // Which tree nodes hold one of this device's leaves.
  std::vector<int> tile_of(d.tree.node_count(), -1);
  for (const int t : device_tiles) tile_of[size_t(d.leaf_node[size_t(t)])] = t;
  return kept_subtree(
      d.tree.node_count(), [&](int i) -> const QuadNode& { return d.tree.node(i); },
      [&](int i) { return tile_of[size_t(i)]; });
}

SubQuadtree restrict_quadtree(const SubQuadtree& tree, const std::vector<int>& tiles) {
  if (tree.nodes.empty() || tiles.empty()) return {};
  int max_tile = -1;
  for (const auto& n : tree.nodes) max_tile = std::max(max_tile, n.tile);
  std::vector<char> wanted(size_t(max_tile + 1), 0);
  for (const int t : tiles)
    if (t >= 0 && t <= max_tile) wanted[size_t(t)] = 1;
  return kept_subtree(
      tree.nodes.size(), [&](int i) -> const SubQuadtree::Node& { return tree.nodes[size_t(i)]; },
      [&](int i) {
        const int t = tree.nodes[size_t(i)].tile;
        return t >= 0 && wanted[size_t(t)] ? t : -1;
      });
}

}  // namespace pray
