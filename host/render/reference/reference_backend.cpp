// host/render/reference — the accuracy ground truth (docs/cli.md): double
// precision, the kernels' traversal step (exact-sign predicates with
// simulation of simplicity, kernels/shared/predicates.h) and an integrator of
// its own (reference_integrator.h).  No early termination above a
// transmittance of 1e-12.  Slow is fine.
#include <algorithm>
#include <array>
#include <cmath>

#include "render/backend.h"
#include "render/reference/reference_integrator.h"
#include "render/tile_worker.h"
#include "render/traverse_params.h"
#include "util/kernel_math.h"
#include "util/parallel.h"

namespace pray {
namespace {

class ReferenceBackend final : public Backend {
 public:
  explicit ReferenceBackend(int threads) : threads_(threads) {}
  std::string name() const override { return "reference"; }
  int device_count() const override { return threads_; }
  std::string device_name(int device) const override {
    return "host thread " + std::to_string(device);
  }

  void render(const FrameContext& ctx, const std::vector<Tile>& tiles,
              const std::vector<std::vector<int>>& device_tiles, FrameBuffers& out,
              FrameCounters& counters) override {
    const PrayTet* tets = ctx.mesh->tets.data();
    const std::vector<float>& cell_s = ctx.mesh->tet_scalar;  // cell data: constant per tet
    const ReferenceIntegrator integrator{ctx.tf.data(), ctx.tf_points};
    const int64_t cap = ctx.effective_step_cap();
    constexpr double kCutoff = 1e-12;
    const PrayTraverseParams_d params = traverse_params<double>(ctx);
    const km::PrayLens_d lens = km::pray_params_lens_d(&params);
    render_tiles_on_threads<double>(
        ctx, tiles, device_tiles, out, counters, screen_,
        [&](const int32_t* entries, int count, double px, double py) {
          RayResult<double> r;
          std::array<double, 3> rgb{0, 0, 0};
          double t = 1;
          const double ray_scale = lens.perspective ? km::pray_lens_ray_scale_d(&lens, px, py) : 1;
          for (int e = 0; e < count && !(r.status & (PRAY_RAY_LOST | PRAY_RAY_TERMINATED)); ++e) {
            km::PrayRay_d ray;
            km::pray_ray_enter_d(&ray, tets, screen_.data(), entries[e], px, py);
            r.status |= PRAY_RAY_ENTERED;
            r.last_entry = e;
            r.path_before_last = r.path;
            for (int where = PRAY_STEP_INSIDE; where == PRAY_STEP_INSIDE;) {
              if (r.steps >= cap) {
                r.status |= PRAY_RAY_LOST;
                break;
              }
              double len, s0, s1;
              int degenerate = 0;
              const int tet = ray.tet;
              const double w0 = ray.z_in;
              where = km::pray_ray_step_d(&ray, tets, screen_.data(), px, py, &len, &s0, &s1,
                                          &degenerate);
              if (lens.perspective)  // eye-space length and scalars (lens.h)
                km::pray_lens_segment_d(ray_scale, w0, ray.z_in, &len, &s0, &s1);
              if (!cell_s.empty()) s0 = s1 = cell_s[size_t(tet)];
              ++r.steps;
              if (degenerate) r.status |= PRAY_RAY_DEGENERATE;
              if (!std::isfinite(len) || !std::isfinite(s1)) {
                r.status |= PRAY_RAY_LOST;
                break;
              }
              r.path += len;
              integrator.segment(len, s0, s1, rgb, t);
              if (t <= kCutoff) {
                r.status |= PRAY_RAY_TERMINATED;
                break;
              }
            }
          }
          r.r = rgb[0], r.g = rgb[1], r.b = rgb[2], r.a = 1 - t;
          return r;
        });
  }

 private:
  int threads_;
  std::vector<double> screen_;
};

}  // namespace

std::unique_ptr<Backend> make_reference_backend(int threads) {
  if (threads <= 0) threads = usable_cpus();
  return std::make_unique<ReferenceBackend>(threads);
}

}  // namespace pray
