// fuzz/entries.h — the fuzz targets' entry points, shared by the libFuzzer
// binaries (fuzz_main.cpp, clang) and the fuzz_smoke test (smoke_test.cpp,
// any compiler), so that CI always runs the same code paths.
//
// Each entry feeds one input to a parser and checks what it promises for
// any input: success, or one InputError line naming the input (images and
// cluster messages: one std::runtime_error line); on success, the
// invariants of the result.  A broken promise aborts (a "crash" to the
// fuzzer); anything else thrown escapes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pray::fuzz {

using Entry = int (*)(const uint8_t* data, size_t size);

int off(const uint8_t* data, size_t size);       // parse_off, then build_mesh
int vtk(const uint8_t* data, size_t size);       // parse_vtk (ASCII and BINARY), then build_mesh
int vtu(const uint8_t* data, size_t size);       // parse_vtu (every layout), then build_mesh
int tetgen(const uint8_t* data, size_t size);    // "<.node bytes>\0<.ele bytes>", then build_mesh
int mesh(const uint8_t* data, size_t size);      // build_mesh on a RawMesh decoded from the bytes
int tf(const uint8_t* data, size_t size);        // a transfer function file
int image(const uint8_t* data, size_t size);     // read_image: EXR, PNG or PPM by magic
int spans(const uint8_t* data, size_t size);     // decode_spans (5-byte header), then a round trip
int messages(const uint8_t* data, size_t size);  // decode_plan, _result or _mesh (first byte)

struct Target {
  const char* name;  // also the folder of its seeds: fuzz/corpus/<name>/
  Entry entry;
};
const std::vector<Target>& targets();

// The heap as a harness sees it (fuzz_smoke: its operator new; libFuzzer:
// the sanitizer's malloc hooks), or null functions where it does not.
struct HeapWatch {
  uint64_t (*in_use)() = nullptr;  // bytes allocated and not freed
  uint64_t (*peak)() = nullptr;    // the most in use since the last reset
  void (*reset)() = nullptr;       // the peak back to what is in use now
};
HeapWatch& heap_watch();

// The vtu entry's second pass parses under this budget (PRAY_MEMORY_LIMIT):
// compressed blocks and element trees that input makes larger than it must
// be refused before they are built.  With a heap watch, the pass may hold
// at most heap_bound(size) bytes more than before it: each allocation is
// checked alone against the budget (a few may be alive at once), small ones
// pass unread up to kAllocationReadEvery (util/memory.h), plus a fixed slack.
uint64_t vtu_budget(size_t size);
uint64_t heap_bound(size_t size);

}  // namespace pray::fuzz
