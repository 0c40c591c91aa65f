// fuzz/fuzz_main.cpp — one libFuzzer binary per entry of entries.h: built
// once per target with -DPRAY_FUZZ_ENTRY=<name> (fuzz/CMakeLists.txt).
// The sanitizer's malloc hooks are the heap watch (entries.h) that the vtu
// entry's budgeted pass is held to.
#include <sanitizer/allocator_interface.h>

#include <atomic>
#include <cstdint>

#include "fuzz/entries.h"

#ifndef PRAY_FUZZ_ENTRY
#error "PRAY_FUZZ_ENTRY must name an entry of fuzz/entries.h"
#endif

namespace {

std::atomic<uint64_t> g_in_use{0}, g_peak{0};

void on_malloc(const volatile void*, size_t size) {
  const uint64_t now = g_in_use.fetch_add(size) + size;
  uint64_t peak = g_peak.load();
  while (now > peak && !g_peak.compare_exchange_weak(peak, now)) {
  }
}

void on_free(const volatile void* p) {
  g_in_use.fetch_sub(__sanitizer_get_allocated_size(const_cast<const void*>(p)));
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
  pray::fuzz::HeapWatch& w = pray::fuzz::heap_watch();
  w.in_use = [] { return g_in_use.load(); };
  w.peak = [] { return g_peak.load(); };
  w.reset = [] { g_peak.store(g_in_use.load()); };
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return pray::fuzz::PRAY_FUZZ_ENTRY(data, size);
}
