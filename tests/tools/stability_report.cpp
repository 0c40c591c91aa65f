// stability_report — every case of the stability suite with every traversal
// method and precision on the cpu backend: lost rays, degenerate rays and
// the error against the reference.  Markdown on stdout (docs/accuracy.md).
// With --silhouettes: the silhouette cases instead, the default method (auto,
// float, tolerance 1e-3) against the reference: rays, pixels covered by one
// and not the other, max error.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "stability_cases.h"

using namespace pray;

namespace {

int silhouettes(Backend& ref, Backend& cpu) {
  std::printf(
      "| case | rays (reference) | rays (default) | pixels covered differently | max error |\n");
  std::printf("|---|---|---|---|---|\n");
  for (const auto& c : stability::silhouette_cases()) {
    const TetMesh mesh = c.mesh();
    const FrameResult r = stability::render_case(ref, c, mesh, PRAY_INTEGRATOR_EXACT,
                                                 PRAY_TRAVERSAL_WATERTIGHT, Precision::Double);
    const FrameResult f = stability::render_case(cpu, c, mesh, PRAY_INTEGRATOR_AUTO,
                                                 PRAY_TRAVERSAL_WATERTIGHT, Precision::Float);
    long long differ = 0;
    for (size_t p = 0; p < f.buffers.status.size(); ++p)
      differ +=
          (f.buffers.status[p] & PRAY_RAY_ENTERED) != (r.buffers.status[p] & PRAY_RAY_ENTERED);
    std::printf("| %s | %lld | %lld | %lld | %.2e |\n", c.name.c_str(),
                static_cast<long long>(r.counters.rays), static_cast<long long>(f.counters.rays),
                differ, stability::image_error(f.buffers.image, r.buffers.image).max_abs);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  auto ref = make_reference_backend(0);
  auto cpu = make_cpu_backend(0);
  if (argc > 1 && std::strcmp(argv[1], "--silhouettes") == 0) return silhouettes(*ref, *cpu);
  std::printf("| case | provokes | method | lost rays | fallback exits | max error | rmse |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const auto& c : stability::cases()) {
    const TetMesh mesh = c.mesh();
    const FrameResult r = stability::render_case(*ref, c, mesh, PRAY_INTEGRATOR_EXACT,
                                                 PRAY_TRAVERSAL_WATERTIGHT, Precision::Double);
    struct Method {
      const char* name;
      int traversal;
      Precision precision;
    };
    for (const Method m :
         {Method{"watertight float", PRAY_TRAVERSAL_WATERTIGHT, Precision::Float},
          Method{"watertight double", PRAY_TRAVERSAL_WATERTIGHT, Precision::Double},
          Method{"plane float", PRAY_TRAVERSAL_PLANE, Precision::Float},
          Method{"plane double", PRAY_TRAVERSAL_PLANE, Precision::Double}}) {
      const FrameResult f =
          stability::render_case(*cpu, c, mesh, PRAY_INTEGRATOR_EXACT, m.traversal, m.precision);
      const auto e = stability::image_error(f.buffers.image, r.buffers.image);
      std::printf("| %s | %s | %s | %lld of %lld | %lld | %.2e | %.2e |\n", c.name.c_str(),
                  c.what.c_str(), m.name, static_cast<long long>(f.counters.lost_rays),
                  static_cast<long long>(f.counters.rays),
                  static_cast<long long>(f.counters.degenerate_rays), e.max_abs, e.rmse);
    }
  }
  return 0;
}
