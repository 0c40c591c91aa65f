// stability_report — every case of the stability suite with every traversal
// method and precision on the cpu backend: lost rays, degenerate rays and
// the error against the reference.  Markdown on stdout (docs/accuracy.md).
#include <cstdio>

#include "stability_cases.h"

using namespace pray;

int main() {
  auto ref = make_reference_backend(0);
  auto cpu = make_cpu_backend(0);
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
