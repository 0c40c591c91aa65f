// host/util/parallel.h — the one way pray runs work on threads: one thread
// per device (the cpu and reference backends' workers, the OpenCL devices'
// host threads) or per chunk of a trivially parallel loop.
// Owns: starting, joining and the exceptions of those threads.  A worker's
// exception never ends the process from its thread (std::terminate): the
// first one is rethrown on the calling thread after every worker joined.
// A thread that cannot be started (no memory for its stack under an
// address-space limit, a process limit) is no error either: its work runs on
// the calling thread instead, so the result is the same, only later.
#pragma once

#include <sched.h>

#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace pray {

// CPUs this process may run on: its affinity (mpirun binds each rank to a
// core or a socket, taskset and cgroup cpusets narrow it), not the
// machine's.  A worker a CPU more would only share a core.
inline int usable_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return int(std::max(1u, std::thread::hardware_concurrency()));
}

// Runs work(i) for every i in [0, n): i = 0 on the calling thread, the others
// on threads of their own (or on the calling thread when one cannot be
// started); returns when all are done.
template <class Work>
void run_on_threads(size_t n, Work&& work) {
  std::vector<std::exception_ptr> errors(n);
  auto guarded = [&](size_t i) {
    try {
      work(i);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  };
  std::vector<char> here(n, 0);  // work items whose thread could not be started
  std::vector<std::thread> pool;
  pool.reserve(n > 0 ? n - 1 : 0);
  for (size_t i = 1; i < n; ++i) {
    try {
      pool.emplace_back(guarded, i);
    } catch (...) {  // std::system_error (EAGAIN): no stack, no thread left
      here[i] = 1;
    }
  }
  if (n > 0) guarded(0);
  for (size_t i = 1; i < n; ++i)
    if (here[i]) guarded(i);
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace pray
