// host/util/fault.h — the test hook that makes a rank or a device fail on
// purpose (docs/reliability.md).
// Owns: the one grammar of PRAY_FAULT, KIND@TARGET[:FRAME], read once:
//   throw@R[:F]  rank R throws at frame F      exit@R[:F]  rank R dies (exit 3)
//   hang@R[:F]   rank R stops answering        cl@D[:F]    OpenCL device D fails
//                                                          after its first batch
//   slow@D       device D of the cpu and reference backends (every rank's)
//                runs at half speed: it waits as long as each tile took
//   resend@R[:F] rank R sends its result twice
//   late@R[:F]   rank R starts rendering its tiles kInjectedDelay late
// Rank 0 is the master, or the only process of a run without MPI.
// TARGET is a number or '*' (every rank or device); without :F every frame.
// Anything else in PRAY_FAULT injects nothing.
#pragma once

#include <chrono>
#include <optional>
#include <string>

namespace pray {

struct InjectedFault {
  std::string kind;  // "throw", "exit", "hang", "cl", "slow", "resend", "late"
  int target = -1;   // rank or device; -1: every one
  int frame = -1;    // -1: every frame
  std::string spec;  // as written, for messages

  bool hits(const std::string& k, int t, int f) const {
    return kind == k && (target < 0 || target == t) && (frame < 0 || frame == f);
  }
};

// `spec` parsed; nullopt when it is not of the grammar above.
std::optional<InjectedFault> parse_fault(const std::string& spec);
// PRAY_FAULT of this process, parsed at the first call.
const std::optional<InjectedFault>& injected_fault();
// True when PRAY_FAULT asks `kind` to fail at `target` in `frame`.
bool fault_injected(const std::string& kind, int target, int frame);
// The faults of a process at a frame: PRAY_FAULT=throw@R throws, exit@R
// exits 3 at once, hang@R sleeps for ever (rank R; frame as above).
void inject_rank_fault(int rank, int frame);
// PRAY_FAULT=late@R: rank R sleeps kInjectedDelay before rendering (a rank
// slowed on purpose, for the tests of the master's overlap).
constexpr std::chrono::milliseconds kInjectedDelay{400};
void inject_rank_delay(int rank, int frame);

}  // namespace pray
