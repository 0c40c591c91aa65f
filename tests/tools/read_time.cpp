// tests/tools/read_time.cpp — how long reading a mesh file takes, parsing
// only (load_mesh_file: bytes to RawMesh, no build_mesh), best of N runs:
// the figure behind docs/benchmarks/loading/NOTES.md's .vtu against legacy .vtk.
//   build/tests/read_time [--runs N] FILE...
// Prints one line per file: the best and the median wall time, tets, points.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "mesh/loaders.h"
#include "util/error.h"

int main(int argc, char** argv) {
  int runs = 5;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc)
      runs = std::max(1, std::atoi(argv[++i]));
    else
      files.push_back(a);
  }
  if (files.empty()) {
    std::fprintf(stderr, "usage: read_time [--runs N] FILE...\n");
    return 2;
  }
  try {
    for (const std::string& f : files) {
      std::vector<double> ms;
      size_t tets = 0, points = 0;
      for (int r = 0; r < runs; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        const pray::RawMesh raw = pray::load_mesh_file(f, pray::FieldRequest{});
        ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
        tets = raw.tet_count(), points = raw.vertex_count();
      }
      std::sort(ms.begin(), ms.end());
      std::printf("%s: best %.0f ms, median %.0f ms (%d runs), %zu tets, %zu points\n", f.c_str(),
                  ms.front(), ms[ms.size() / 2], runs, tets, points);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "read_time: %s\n", e.what());
    return pray::exit_code_of(e);
  }
  return 0;
}
