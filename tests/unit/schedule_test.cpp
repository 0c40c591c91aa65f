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

TEST(Makespan, RandomIsARoundRobinOfAShuffle) {
  const auto a = assign_random(10, 3, 42);
  EXPECT_EQ(a[0].size(), 4u);
  EXPECT_EQ(a[2].size(), 3u);
  EXPECT_EQ(assign_random(10, 3, 42), a);
}

}  // namespace
}  // namespace pray
