// Quadtree decomposition (Rule 1, critical value adjustment, section 4.1.1),
// cost maps and sub-quadtrees (Figure 4.9).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "mesh/scenes.h"
#include "plan/frame_planner.h"
#include "render/single_frame.h"
#include "schedule/schedule.h"
#include "tiling/quadtree.h"
#include "tiling/regular.h"

namespace pray {
namespace {

// A random, spatially coherent cost map: a few blobs of random strength.
CostMap random_map(int w, int h, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> c(size_t(w) * size_t(h), 0.0);
  const int blobs = 1 + int(u(rng) * 4);
  for (int b = 0; b < blobs; ++b) {
    const double cx = u(rng) * w, cy = u(rng) * h, r = 2 + u(rng) * w / 3, s = 1 + u(rng) * 40;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double d2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (r * r);
        if (d2 < 1) c[size_t(y) * size_t(w) + size_t(x)] += std::floor(s * (1 - d2));
      }
  }
  return CostMap(w, h, std::move(c));
}

void expect_rule1(const Quadtree& t, double w) {
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    const QuadNode& n = t.node(i);
    if (n.leaf()) {
      if (t.splittable(i)) {
        ASSERT_LE(n.cost, w) << "leaf above W";
      }
    } else {
      ASSERT_GE(n.cost, w) << "internal node below W";
      for (int c : n.child) stack.push_back(c);
    }
  }
}

void expect_partition(const std::vector<Tile>& tiles, int w, int h) {
  std::vector<int> hits(size_t(w) * size_t(h), 0);
  for (const auto& t : tiles)
    for (int y = t.y0; y < t.y1; ++y)
      for (int x = t.x0; x < t.x1; ++x) ++hits[size_t(y) * size_t(w) + size_t(x)];
  for (int v : hits) ASSERT_EQ(v, 1);
}

TEST(CostMap, RefillInPlaceEqualsAFreshMap) {
  // The planner refills last frame's map every frame (storage reused), also
  // across a change of image size: every rectangle sum must be the fresh
  // map's, bitwise.
  std::mt19937 rng(5);
  CostMap reused = random_map(20, 10, rng);
  for (const auto& [w, h] :
       std::vector<std::pair<int, int>>{{37, 23}, {37, 23}, {12, 40}, {64, 64}}) {
    const CostMap fresh = random_map(w, h, rng);
    reused.refill(w, h, [&](size_t i) { return fresh.values()[i]; });
    ASSERT_EQ(reused.width(), w);
    ASSERT_EQ(reused.height(), h);
    ASSERT_EQ(reused.values(), fresh.values());
    for (int trial = 0; trial < 200; ++trial) {
      const int x0 = int(rng() % unsigned(w)), y0 = int(rng() % unsigned(h));
      const int x1 = x0 + int(rng() % unsigned(w - x0 + 1)),
                y1 = y0 + int(rng() % unsigned(h - y0 + 1));
      ASSERT_EQ(reused.rect_sum(x0, y0, x1, y1), fresh.rect_sum(x0, y0, x1, y1))
          << w << "x" << h << " [" << x0 << "," << x1 << ")x[" << y0 << "," << y1 << ")";
    }
  }
}

TEST(Quadtree, Rule1HoldsAfterEveryRearrangement) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 40 + int(rng() % 50), h = 30 + int(rng() % 60);
    const CostMap map = random_map(w, h, rng);
    const CostModel model{&map, 1.0};
    Quadtree t = Quadtree::full(w, h, int(rng() % 4), 2);
    t.update_costs(model);
    for (int k = 0; k < 6; ++k) {  // successive limits, up and down
      const double limit = 1 + double(rng() % 4000);
      t.rearrange(limit, model);
      expect_rule1(t, limit);
      std::vector<Tile> tiles;
      for (int i : t.leaves()) tiles.push_back(t.node(i).rect);
      expect_partition(tiles, w, h);
    }
  }
}

// The cap after Rule 1: joins of four leaves into their parent, the
// cheapest parent first, until the tree has at most the cap's leaves; the
// tiles still partition the screen and no parent dearer than one left
// joinable was joined before it.
TEST(Quadtree, JoinCheapestBringsTheTreeToTheCap) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 30; ++trial) {
    const int w = 64 + int(rng() % 64), h = 64 + int(rng() % 64);
    const CostMap map = random_map(w, h, rng);
    const CostModel model{&map, 1.0};
    Quadtree t = Quadtree::full(w, h, 3, 2);  // 64 leaves
    t.update_costs(model);
    const int64_t cap = 4 + int64_t(rng() % 50);
    const int joins = t.join_cheapest(cap);
    const auto leaves = t.leaves();
    EXPECT_LE(int64_t(leaves.size()), cap);
    EXPECT_GT(int64_t(leaves.size()) + 3, cap);  // one join fewer would pass it
    EXPECT_EQ(int64_t(leaves.size()), 64 - 3 * joins);
    std::vector<Tile> tiles;
    double joined_max = 0;
    for (int i : leaves) {
      tiles.push_back(t.node(i).rect);
      if (t.node(i).depth == 2) joined_max = std::max(joined_max, t.node(i).cost);
    }
    expect_partition(tiles, w, h);
    // every depth-2 parent still split costs at least what any joined one cost
    for (size_t i = 0; i < t.node_count(); ++i) {
      if (!t.node(int(i)).leaf() && t.node(int(i)).depth == 2) {
        EXPECT_GE(t.node(int(i)).cost, joined_max * (1 - 1e-12));
      }
    }
  }
  Quadtree small = Quadtree::full(64, 64, 1, 4);
  EXPECT_EQ(small.join_cheapest(16), 0);  // already under the cap
  EXPECT_EQ(small.leaves().size(), 4u);
}

TEST(Quadtree, ChildrenAreCounterClockwiseFromLowerLeft) {
  const Quadtree t = Quadtree::full(64, 64, 1, 4);
  const auto& r = t.node(0);
  EXPECT_EQ(t.node(r.child[0]).rect.y0, 32);  // lower left: bottom half (rows grow down)
  EXPECT_EQ(t.node(r.child[0]).rect.x0, 0);
  EXPECT_EQ(t.node(r.child[1]).rect.x0, 32);  // lower right
  EXPECT_EQ(t.node(r.child[2]).rect.y0, 0);   // upper right
  EXPECT_EQ(t.node(r.child[3]).rect.x1, 32);  // upper left
}

TEST(Quadtree, Figure47DensityDisplacement) {
  // dg = 1, W = 6: (dg + 1)(W + 1) = 14 density possibilities; with h = 2,
  // dD = 6 * 4^2 / 14 = 6.857 / A_image, as printed in Figure 4.7.
  EXPECT_EQ((1 + 1) * (6 + 1), 14);
  EXPECT_NEAR(density_displacement(6, 2, 1), 6.857, 1e-3);
  // Section 4.1.1's example: dg = 1, W = 2 -> (dg + 1)(W + 1) = 6.
  EXPECT_NEAR(density_displacement(2, 0, 1), 2.0 / 6.0, 1e-12);
}

TEST(Quadtree, EventDrivenAdjustmentEqualsTheLiteralLoop) {
  std::mt19937 rng(17);
  int long_loops = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int w = 32 + int(rng() % 33), h = 32 + int(rng() % 33);
    const CostMap map = random_map(w, h, rng);
    const CostModel model{&map, 1.0};
    const double p = 1.5 + double(rng() % 30) / 10.0;
    Quadtree start = Quadtree::full(w, h, 1 + int(rng() % 3), 2);
    const int leaves0 = int(start.leaves().size());
    // previous frame's tree: a rearranged one
    start.update_costs(model);
    start.rearrange(map.total() / 7 + 1, model);
    Quadtree literal = start;
    const double w_literal = literal_critical_value(literal, model, p, leaves0);
    const Decomposition fast = adapt(start, model, p, leaves0);
    long_loops += fast.rounds > 20;
    SCOPED_TRACE("trial " + std::to_string(trial));
    EXPECT_DOUBLE_EQ(fast.critical_w, w_literal);
    std::vector<Tile> a, b = fast.tiles;
    for (int i : literal.leaves()) a.push_back(literal.node(i).rect);
    auto key = [](const Tile& t) { return std::make_tuple(t.y0, t.x0, t.y1, t.x1); };
    auto less = [&](const Tile& x, const Tile& y) { return key(x) < key(y); };
    std::sort(a.begin(), a.end(), less);
    std::sort(b.begin(), b.end(), less);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(key(a[i]), key(b[i]));
    expect_partition(fast.tiles, w, h);
  }
  EXPECT_GT(long_loops, 30);  // most trials really ran many rounds of W - 1
}

// The ratios dD_j / dD_{j-1} that eq. (4.9) compares with p in the literal
// loop's first `rounds` rounds: the values of p where its answer changes.
std::vector<double> deciding_ratios(Quadtree tree, const CostModel& model, int leaves0,
                                    int rounds) {
  tree.update_costs(model);
  double w = tree.node(0).cost / double(std::max(1, leaves0));
  tree.rearrange(w, model);
  double before = density_displacement(w, tree.height(), tree.generational_difference());
  std::vector<double> ratios;
  for (int j = 1; j < rounds && w - 1 > 0; ++j) {
    w -= 1;
    tree.rearrange(w, model);
    const double now = density_displacement(w, tree.height(), tree.generational_difference());
    ratios.push_back(now / before);
    before = now;
  }
  return ratios;
}

// The test above draws p on a 0.1 grid: the event-driven loop started at
// round 1 instead of 0 (it skips a first round that splits) disagreed with
// the literal loop for 24 of 36,000 random (map, p) pairs, none on the
// grid.  Here p is each ratio eq. (4.9) meets in the first rounds, a hair
// above and below it (where the answer changes), and random p; the maps
// include uniform ones on whole quadrants, whose leaves all cost exactly W0
// and split in round 1.
TEST(Quadtree, EventDrivenAdjustmentEqualsTheLiteralLoopAtEveryDecidingP) {
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> random_p(1.0, 5.0);
  int pairs = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const bool uniform = trial % 3 == 0;
    const int w = uniform ? 16 << (rng() % 3) : 32 + int(rng() % 33);
    const int h = uniform ? 16 << (rng() % 3) : 32 + int(rng() % 33);
    const CostMap map =
        uniform ? CostMap(w, h, std::vector<double>(size_t(w) * size_t(h), double(1 + rng() % 4)))
                : random_map(w, h, rng);
    const CostModel model{&map, 1.0};
    Quadtree start = Quadtree::full(w, h, 1 + int(rng() % 3), 2);
    const int leaves0 = int(start.leaves().size());
    start.update_costs(model);
    if (!uniform) start.rearrange(map.total() / double(2 + rng() % 12) + 1, model);
    std::vector<double> ps;
    for (const double r : deciding_ratios(start, model, leaves0, 40))
      ps.insert(ps.end(), {r, std::nextafter(r, 0.0), std::nextafter(r, 10.0)});
    for (int k = 0; k < 4; ++k) ps.push_back(random_p(rng));
    for (const double p : ps) {
      if (!(p > 1)) continue;
      Quadtree literal = start;
      const double w_literal = literal_critical_value(literal, model, p, leaves0);
      const Decomposition fast = adapt(start, model, p, leaves0);
      ++pairs;
      ASSERT_EQ(fast.critical_w, w_literal) << "trial " << trial << ", p " << p;
      ASSERT_EQ(fast.tiles.size(), literal.leaves().size()) << "trial " << trial << ", p " << p;
    }
  }
  EXPECT_GT(pairs, 1000);
}

// With a balance test the adjustment stops at the first round whose tree it
// accepts: the event-driven loop and the literal one still agree.
TEST(Quadtree, BalanceStopEqualsTheLiteralLoop) {
  std::mt19937 rng(29);
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 32 + int(rng() % 33), h = 32 + int(rng() % 33);
    const CostMap map = random_map(w, h, rng);
    const CostModel model{&map, 1.0};
    const size_t wanted = 4 + rng() % 40;  // "balanced" once there are this many leaves
    const BalanceTest enough = [wanted](const std::vector<double>& c) {
      return c.size() >= wanted;
    };
    Quadtree start = Quadtree::full(w, h, 1, 2);
    const int leaves0 = int(start.leaves().size());
    Quadtree literal = start;
    const double w_literal = literal_critical_value(literal, model, 2.9, leaves0, 1 << 22, enough);
    const Decomposition fast = adapt(start, model, 2.9, leaves0, enough);
    SCOPED_TRACE("trial " + std::to_string(trial));
    EXPECT_DOUBLE_EQ(fast.critical_w, w_literal);
    EXPECT_EQ(fast.tiles.size(), literal.leaves().size());
    expect_partition(fast.tiles, w, h);
  }
}

// max_leaves caps the tree: a round that would pass it splits leaves up to
// the cap (within 3 of it) and ends there; under the cap, the tree is the
// uncapped one.
TEST(Quadtree, TheLeafCapStopsWithTheDearestSplit) {
  std::mt19937 rng(31);
  for (int trial = 0; trial < 20; ++trial) {
    const CostMap map = random_map(128, 128, rng);
    const CostModel model{&map, 1.0};
    Quadtree start = Quadtree::full(128, 128, 1, 2);
    const int leaves0 = int(start.leaves().size());
    const BalanceTest never = [](const std::vector<double>&) { return false; };
    const Decomposition free = adapt(start, model, 2.9, leaves0, never);
    const int cap = 16 + int(rng() % 200);
    const Decomposition capped = adapt(start, model, 2.9, leaves0, never, cap);
    SCOPED_TRACE("trial " + std::to_string(trial));
    EXPECT_LE(int(capped.tiles.size()), cap);
    EXPECT_GT(int(capped.tiles.size()), std::min(cap, int(free.tiles.size())) - 3);
    expect_partition(capped.tiles, 128, 128);
    if (int(free.tiles.size()) <= cap) {
      EXPECT_EQ(capped.tiles.size(), free.tiles.size());
    }
  }
}

TEST(Quadtree, AdaptationIsStableFromFrameToFrame) {
  std::mt19937 rng(5);
  const CostMap map = random_map(256, 256, rng);
  const CostModel model{&map, 1.0};
  Decomposition d = first_decomposition(256, 256, 2);
  const int leaves0 = int(d.tiles.size());
  d = adapt(d.tree, model, 2.9, leaves0);
  const size_t tiles = d.tiles.size();
  for (int k = 0; k < 5; ++k) {  // the same estimate again: the same tree
    d = adapt(d.tree, model, 2.9, leaves0);
    EXPECT_EQ(d.tiles.size(), tiles);
  }
}

TEST(SubQuadtree, HoldsExactlyTheDevicesLeaves) {
  std::mt19937 rng(9);
  const CostMap map = random_map(128, 96, rng);
  Decomposition d = first_decomposition(128, 96, 3);
  d = adapt(d.tree, CostModel{&map, 1.0}, 2.9, int(d.tiles.size()));
  const auto assignment = assign_makespan(d.costs, 3);
  for (const auto& list : assignment) {
    const SubQuadtree s = sub_quadtree(d, list);
    std::vector<int> found;
    for (const auto& n : s.nodes)
      if (n.tile >= 0) found.push_back(n.tile);
    std::vector<int> want = list;
    std::sort(found.begin(), found.end());
    std::sort(want.begin(), want.end());
    EXPECT_EQ(found, want);
  }
}

}  // namespace
}  // namespace pray
namespace pray {
namespace {

// A cost map on cells sums pixel rectangles as if each cell's cost were
// spread evenly over its pixels (the last column and row of cells narrower).
TEST(CostMap, ACellsCostIsSpreadEvenlyOverItsPixels) {
  const CellGrid grid{10, 7, 4};  // cells of 4x4, 2x4, 4x3 and 2x3 pixels
  std::vector<double> cell_cost(grid.count());
  for (size_t i = 0; i < cell_cost.size(); ++i) cell_cost[i] = 1.0 + double(i * i);
  CostMap map;
  map.refill(grid, [&](size_t i) { return cell_cost[i]; });
  const auto by_pixel = [&](int x0, int y0, int x1, int y1) {
    double s = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const size_t c = grid.cell_of(x, y);
        s += cell_cost[c] / double(grid.rect(c).pixels());
      }
    return s;
  };
  for (int x0 = 0; x0 <= 10; ++x0)
    for (int x1 = x0; x1 <= 10; ++x1)
      for (int y0 = 0; y0 <= 7; y0 += 2)
        for (int y1 = y0; y1 <= 7; ++y1)
          ASSERT_NEAR(map.rect_sum(x0, y0, x1, y1), by_pixel(x0, y0, x1, y1), 1e-9)
              << x0 << " " << y0 << " " << x1 << " " << y1;
}

}  // namespace
}  // namespace pray
