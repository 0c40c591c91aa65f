#include "schedule/schedule.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>
#include <random>

namespace pray {

std::vector<std::vector<int>> assign_makespan(const std::vector<double>& costs, int devices,
                                              const std::vector<double>& weights) {
  const size_t m = size_t(std::max(1, devices));
  std::vector<std::vector<int>> out(m);
  // L: tiles in decreasing order of cost (stable, so equal costs keep order).
  std::vector<int> order(costs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return costs[size_t(a)] > costs[size_t(b)]; });
  std::vector<double> speed(m, 1.0);
  bool equal = true;
  for (size_t d = 0; d < m && d < weights.size(); ++d) {
    if (weights[d] > 0) speed[d] = weights[d];
    equal = equal && speed[d] == speed[0];
  }
  std::vector<double> load(m, 0.0);
  if (!equal) {
    // Unequal devices: each tile to the device that would finish first
    // with it, (load + cost) / speed; ties to the lower index.
    for (const int tile : order) {
      const double c = costs[size_t(tile)];
      size_t best = 0;
      for (size_t d = 1; d < m; ++d)
        if ((load[d] + c) / speed[d] < (load[best] + c) / speed[best]) best = d;
      out[best].push_back(tile);
      load[best] += c;
    }
    return out;
  }
  // Equal devices: the one that finishes first with a tile is the least
  // loaded.  R: devices by increasing load; each tile goes to the first.
  struct Slot {
    double finish;
    size_t device;
    bool operator>(const Slot& o) const {
      return finish != o.finish ? finish > o.finish : device > o.device;
    }
  };
  std::priority_queue<Slot, std::vector<Slot>, std::greater<Slot>> r;
  for (size_t d = 0; d < m; ++d) r.push({0.0, d});
  for (const int tile : order) {
    Slot s = r.top();
    r.pop();
    out[s.device].push_back(tile);
    load[s.device] += costs[size_t(tile)];
    r.push({load[s.device], s.device});
  }
  return out;
}

std::vector<double> throughput_weights(const std::vector<double>& work,
                                       const std::vector<double>& ms) {
  std::vector<double> rate(work.size(), 0.0);
  double sum = 0;
  int known = 0;
  for (size_t d = 0; d < work.size(); ++d) {
    if (d < ms.size() && ms[d] > 0 && work[d] > 0) {
      rate[d] = work[d] / ms[d];
      sum += rate[d];
      ++known;
    }
  }
  if (known == 0) return std::vector<double>(work.size(), 1.0);
  const double mean = sum / known;
  for (double& r : rate) r = r > 0 ? r / mean : 1.0;  // a device that did nothing: average
  return rate;
}

std::vector<double> blend_weights(const std::vector<double>& used,
                                  const std::vector<double>& measured) {
  std::vector<double> out(measured.size(), 1.0);
  for (size_t d = 0; d < measured.size(); ++d) {
    const double now = measured[d] > 0 ? measured[d] : 1.0;
    const double before = d < used.size() && used[d] > 0 ? used[d] : now;
    out[d] = std::clamp(std::sqrt(before * now), 0.25, 4.0);
  }
  return out;
}

std::vector<std::vector<int>> assign_random(size_t tiles, int devices, uint64_t seed) {
  const size_t m = size_t(std::max(1, devices));
  std::vector<int> order(tiles);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<std::vector<int>> out(m);
  for (size_t i = 0; i < order.size(); ++i) out[i % m].push_back(order[i]);
  return out;
}

std::vector<double> device_loads(const std::vector<std::vector<int>>& assignment,
                                 const std::vector<double>& costs) {
  std::vector<double> loads;
  loads.reserve(assignment.size());
  for (const auto& tiles : assignment) {
    double sum = 0;
    for (const int t : tiles) sum += costs[size_t(t)];
    loads.push_back(sum);
  }
  return loads;
}

double load_imbalance(const std::vector<double>& times) {
  if (times.empty()) return 0;
  const double mx = *std::max_element(times.begin(), times.end());
  if (!(mx > 0)) return 0;
  const double avg = std::accumulate(times.begin(), times.end(), 0.0) / double(times.size());
  return 1 - avg / mx;
}

}  // namespace pray
