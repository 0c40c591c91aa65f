// host/util/cancel.h — stopping a render early from another thread (Ctrl-C
// in the Python module).  Owns: the flag a caller raises and the work polls
// at its cancellation points (between tiles and batches of tiles), and the
// exception the work then throws.  A null flag is never raised.
#pragma once

#include <atomic>
#include <stdexcept>

namespace pray {

using CancelFlag = std::atomic<bool>;

class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("render cancelled") {}
};

// Throws Cancelled when the flag is raised.
inline void throw_if_cancelled(const CancelFlag* flag) {
  if (flag && flag->load(std::memory_order_relaxed)) throw Cancelled();
}

}  // namespace pray
