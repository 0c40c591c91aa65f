// Makespan (LPT, section 4.1.2) and the random baseline: Figure 4.8, Graham's
// bound, device weights (host/schedule).
#include "schedule/schedule.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace pray {
namespace {

TEST(Makespan, Figure48SevenTilesOnTwoDevices) {
  const std::vector<double> costs = {4, 17, 1, 3, 2, 1, 2};
  const auto a = assign_makespan(costs, 2);
  const auto loads = device_loads(a, costs);
  EXPECT_EQ(loads[0], 17);
  EXPECT_EQ(loads[1], 13);
  EXPECT_NEAR(load_imbalance(loads), 1 - 15.0 / 17.0, 1e-12);
}

TEST(Makespan, LptIsWithinGrahamsBoundOfOptimal) {
  std::mt19937 rng(23);
  for (int trial = 0; trial < 300; ++trial) {
    const int m = 2 + int(rng() % 2), n = 3 + int(rng() % 6);
    std::vector<double> costs;
    for (int i = 0; i < n; ++i) costs.push_back(double(1 + rng() % 20));
    // brute force the optimal makespan over all m^n assignments
    double best = 1e30;
    std::vector<int> pick(size_t(n), 0);
    for (;;) {
      std::vector<double> load(size_t(m), 0);
      for (int i = 0; i < n; ++i) load[size_t(pick[size_t(i)])] += costs[size_t(i)];
      best = std::min(best, *std::max_element(load.begin(), load.end()));
      int i = 0;
      while (i < n && ++pick[size_t(i)] == m) pick[size_t(i++)] = 0;
      if (i == n) break;
    }
    const auto loads = device_loads(assign_makespan(costs, m), costs);
    const double lpt = *std::max_element(loads.begin(), loads.end());
    EXPECT_LE(lpt, (4.0 / 3.0 - 1.0 / (3.0 * m)) * best + 1e-9);
  }
}

TEST(Makespan, WeightsMakeUnequalDevicesFinishTogether) {
  const std::vector<double> costs(60, 1.0);
  const auto a = assign_makespan(costs, 2, {1.0, 2.0});
  const auto loads = device_loads(a, costs);
  EXPECT_NEAR(loads[1] / loads[0], 2.0, 0.1);
}

// Weighted LPT sends each tile to the device that would finish first with
// it: devices of speeds 1, 2 and 4 finish within 3% of each other (eq. 4.10
// on finishing times), which equal weights are far from.
TEST(Makespan, UnequalDevicesFinishTogetherWithTheirSpeeds) {
  std::mt19937 rng(3);
  std::vector<double> costs;
  for (int i = 0; i < 120; ++i) costs.push_back(1 + double(rng() % 100));
  const std::vector<double> speed = {1, 2, 4};
  auto finish = [&](const std::vector<std::vector<int>>& a) {
    auto loads = device_loads(a, costs);
    for (size_t d = 0; d < loads.size(); ++d) loads[d] /= speed[d];
    return load_imbalance(loads);
  };
  EXPECT_LE(finish(assign_makespan(costs, 3, speed)), 0.03);
  EXPECT_GT(finish(assign_makespan(costs, 3)), 0.3);
  // earliest finish, not least load / speed: one big tile goes to the fast device
  const auto one = assign_makespan({10, 1}, 2, {1, 4});
  EXPECT_EQ(one[1].front(), 0);
}

TEST(Makespan, ThroughputWeightsAreNormalisedOverAllDevicesAtOnce) {
  // two ranks of two devices; the second rank is half as fast
  const auto w = throughput_weights({100, 100, 50, 50}, {10, 10, 10, 10});
  ASSERT_EQ(w.size(), 4u);
  EXPECT_NEAR(w[0] / w[2], 2.0, 1e-12);  // the slower rank stays slower
  EXPECT_NEAR((w[0] + w[1] + w[2] + w[3]) / 4, 1.0, 1e-12);
  // a device that measured nothing counts as average
  const auto u = throughput_weights({100, 0}, {10, 0});
  EXPECT_EQ(u[1], 1.0);
}

TEST(Makespan, RandomIsARoundRobinOfAShuffle) {
  const auto a = assign_random(10, 3, 42);
  EXPECT_EQ(a[0].size(), 4u);
  EXPECT_EQ(a[2].size(), 3u);
  EXPECT_EQ(assign_random(10, 3, 42), a);
}

}  // namespace
}  // namespace pray

namespace pray {
namespace {

// --device-weights measured (the default): a device that stays twice as
// slow (the master's, whose core also merges) converges to half the speed,
// frame by frame, and gets half the work; one frame's jitter moves a
// device's speed by half of it.
TEST(Schedule, MeasuredWeightsConvergeToTheDevicesRates) {
  std::vector<double> used;  // equal at first
  const std::vector<double> rates = {0.5, 1.5};
  for (int frame = 0; frame < 8; ++frame) used = blend_weights(used, rates);
  EXPECT_NEAR(used[0], 0.5, 1e-9);
  EXPECT_NEAR(used[1], 1.5, 1e-9);
  const std::vector<double> jitter = blend_weights({1.0, 1.0}, {1.21, 1.0});
  EXPECT_NEAR(jitter[0], 1.1, 1e-9);
  EXPECT_EQ(blend_weights({}, {100.0, 0.0}), (std::vector<double>{4.0, 1.0}));
  std::vector<double> costs(40, 1.0);
  const auto loads = device_loads(assign_makespan(costs, 2, used), costs);
  EXPECT_NEAR(loads[0] / loads[1], 1.0 / 3.0, 0.1);
}

}  // namespace
}  // namespace pray
