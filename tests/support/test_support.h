// tests/support/test_support.h — small helpers shared by the test folders.
#pragma once

#include <string>

#include "mesh/mesh.h"

// PRAY_TEST_SANITIZED: built with ASan or TSan, whose shadow memory makes
// address-space limits and peak-memory figures meaningless.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define PRAY_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define PRAY_TEST_SANITIZED 1
#endif
#endif

namespace pray::test {

// A fresh directory under the build tree (or /tmp), removed at exit.
std::string temp_dir(const std::string& tag);

// Writes text to path (creating parents); returns path.
std::string write_file(const std::string& path, const std::string& text);

// Runs the pray binary (env PRAY_BINARY, set by CTest) with arguments.
struct RunResult {
  int exit_code = -1;
  std::string out, err;
};
// env: "NAME=value ..." prefixed to the command line.
RunResult run_pray(const std::string& args, const std::string& env = "");

std::string read_file(const std::string& path);

// An .off mesh of n thin slabs stacked along z, apart from each other (each
// a box split into 6 tetrahedra): seen along z every pixel's ray enters the
// mesh n times, n entries per pixel.
std::string slabs_off(int n);

// Two unit cubes (hexahedra) stacked along z.  With `crack`, the 4 vertices
// of the face between them are given twice, once per cube: the faces
// coincide under different ids.
RawMesh cracked_cubes(bool crack);

}  // namespace pray::test
