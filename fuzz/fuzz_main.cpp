// fuzz/fuzz_main.cpp — one libFuzzer binary per entry of entries.h: built
// once per target with -DPRAY_FUZZ_ENTRY=<name> (fuzz/CMakeLists.txt).
#include "fuzz/entries.h"

#ifndef PRAY_FUZZ_ENTRY
#error "PRAY_FUZZ_ENTRY must name an entry of fuzz/entries.h"
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return pray::fuzz::PRAY_FUZZ_ENTRY(data, size);
}
