// host/schedule/schedule.h — assignment of tiles to rendering devices.
// Owns: Graham's LPT "Makespan reduction" heuristic (section 4.1.2, a
// (4/3 - 1/(3m))-approximation), the random round-robin baseline of chapter 5,
// device weights (relative throughput) and the load imbalance of eq. (4.10).
// Sees only costs, never pixels or meshes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pray {

// How tiles are assigned: Makespan (LPT) or the random baseline.
enum class Assignment { Makespan, Random };

// Tiles (by index into costs) per device: Graham's LPT, each tile in
// decreasing cost to the device that would finish first with it.
// weights[d] is device d's relative speed (empty = all 1): a device's
// finishing time is load / weight.  Deterministic: ties go to the lower
// device index, equal costs keep their order.
std::vector<std::vector<int>> assign_makespan(const std::vector<double>& costs, int devices,
                                              const std::vector<double>& weights = {});

// Tiles shuffled with `seed`, then dealt round-robin (the "traditional
// parallel raycast" of section 5.1).
std::vector<std::vector<int>> assign_random(size_t tiles, int devices, uint64_t seed);

// Relative speeds of devices from what each did in a frame (work units and
// milliseconds): rates normalised to mean 1 over all devices at once (a
// rank's devices are not normalised among themselves, so a slower node
// stays slower); a device with no measurement gets 1.
std::vector<double> throughput_weights(const std::vector<double>& work,
                                       const std::vector<double>& ms);

// The speeds the next frame is planned with (--device-weights measured):
// each device's measured rate blended with the speed it was planned with,
// half each (geometric mean), so that one frame's jitter moves a device's
// share by half of it while a device that stays slower (the master, whose
// core also merges and sends) converges to its rate; within [1/4, 4].
// Empty `used`: the measured rates.
std::vector<double> blend_weights(const std::vector<double>& used,
                                  const std::vector<double>& measured);

// Sum of costs per device.
std::vector<double> device_loads(const std::vector<std::vector<int>>& assignment,
                                 const std::vector<double>& costs);

// Eq. (4.10): 1 - avg / max over the devices' times (0 when max is 0).
double load_imbalance(const std::vector<double>& times);

}  // namespace pray
