// host/util/watchdog.h — the end of a run that stopped making progress.
// Owns: a thread that waits while a step runs and, when the step does not
// finish within its time, prints one line and ends the process (exit 1).
// A hung OpenCL queue blocks its host thread inside the driver for ever: no
// exception can reach it, so the watchdog ends the process instead (the
// cluster's receives have their own timeouts, mpi_session.h).
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace pray {

// Timeouts from this many seconds on (about 31 years; also +inf) are no
// limit: the steady clock's nanoseconds would overflow before the deadline.
constexpr double kNoTimeout = 1e9;

class Watchdog {
 public:
  // timeout_s >= kNoTimeout: steps are never timed out.
  explicit Watchdog(double timeout_s);
  ~Watchdog();
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

  // Starts timing a step: unless disarm() comes within the timeout, the
  // process prints "<what> did not finish within <t> s (--timeout)" and
  // exits with code 1.
  void arm(const std::string& what);
  void disarm();

 private:
  void watch();

  std::chrono::duration<double> timeout_;
  std::mutex mutex_;
  std::condition_variable changed_;
  bool armed_ = false, stop_ = false;
  unsigned long generation_ = 0;
  std::string what_;
  std::chrono::steady_clock::time_point deadline_;
  std::thread thread_;
};

}  // namespace pray
