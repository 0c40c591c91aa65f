// host/util/timer.h — wall-clock time of the phases a run reports.
// Owns: the clock every phase time in stats.json is read from and the one
// helper that turns a start time into milliseconds.
#pragma once

#include <chrono>

namespace pray {

using Clock = std::chrono::steady_clock;

// Milliseconds from `since` to now.
inline double ms_since(Clock::time_point since) {
  return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
}

}  // namespace pray
