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

}  // namespace pray::fuzz
