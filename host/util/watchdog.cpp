#include "util/watchdog.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "util/log.h"

namespace pray {

Watchdog::Watchdog(double timeout_s) : timeout_(timeout_s), thread_([this] { watch(); }) {}

Watchdog::~Watchdog() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void Watchdog::arm(const std::string& what) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    armed_ = true;
    ++generation_;
    what_ = what;
    if (timeout_.count() < kNoTimeout)
      deadline_ = std::chrono::steady_clock::now() +
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(timeout_);
  }
  changed_.notify_all();
}

void Watchdog::disarm() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    armed_ = false;
    ++generation_;
  }
  changed_.notify_all();
}

void Watchdog::watch() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return stop_ || armed_; });
    if (stop_) return;
    const unsigned long armed_at = generation_;
    const auto moved = [&] { return stop_ || generation_ != armed_at; };
    if (!(timeout_.count() < kNoTimeout)) {  // no limit: wait for the step's end
      changed_.wait(lock, moved);
      continue;
    }
    const bool changed = changed_.wait_until(lock, deadline_, moved);
    if (changed) continue;
    // The step is still running past its deadline: it will not return.
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%g", timeout_.count());
    log_error(what_ + " did not finish within " + seconds +
              " s (--timeout; a device or its queue hung?)");
    std::fflush(stdout);
    std::_Exit(1);
  }
}

}  // namespace pray
