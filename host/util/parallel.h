// host/util/parallel.h — the one way pray runs work on threads: one thread
// per device (the cpu and reference backends' workers, the OpenCL devices'
// host threads) or per chunk of a trivially parallel loop.
// Owns: starting, joining and the exceptions of those threads.  A worker's
// exception never ends the process from its thread (std::terminate): the
// first one is rethrown on the calling thread after every worker joined.
#pragma once

#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace pray {

// Runs work(i) for every i in [0, n): i = 0 on the calling thread, the others
// on threads of their own; returns when all are done.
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
  std::vector<std::thread> pool;
  pool.reserve(n > 0 ? n - 1 : 0);
  for (size_t i = 1; i < n; ++i) pool.emplace_back(guarded, i);
  if (n > 0) guarded(0);
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace pray
