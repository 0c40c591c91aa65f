// host/render/cpu — the fast C++ path: the kernels' own maths
// (kernels/shared, pray_trace_ray) on host threads, one thread per device,
// float by default.  Mirrors the OpenCL backend pixel for pixel.  Where the
// CPU has a vector target with FMA and the frame is one the lanes cover
// (float, watertight, constant or auto, point data), each thread walks its
// tiles' rays in SIMD lanes (ray_lanes.h), bitwise the same.
#include <algorithm>
#include <type_traits>

#include "render/backend.h"
#include "render/cpu/ray_lanes.h"
#include "render/tile_worker.h"
#include "render/traverse_params.h"
#include "util/kernel_math.h"
#include "util/parallel.h"

namespace pray {
namespace {

class CpuBackend final : public Backend {
 public:
  CpuBackend(int threads, bool lanes) : threads_(threads), lanes_(lanes && ray_lanes_width() > 0) {}
  std::string name() const override { return "cpu"; }
  int device_count() const override { return threads_; }
  std::string device_name(int device) const override {
    // the vector path, where there is one (stats.json's backend_devices)
    return "host thread " + std::to_string(device) +
           (lanes_
                ? " (" + ray_lanes_target() + " lanes x" + std::to_string(ray_lanes_width()) + ")"
                : "");
  }

  void render(const FrameContext& ctx, const std::vector<Tile>& tiles,
              const std::vector<std::vector<int>>& device_tiles, FrameBuffers& out,
              FrameCounters& counters) override {
    if (ctx.precision == Precision::Double)
      run<double>(ctx, tiles, device_tiles, out, counters, screen_d_);
    else
      run<float>(ctx, tiles, device_tiles, out, counters, screen_f_);
  }

 private:
  template <class Real>
  void run(const FrameContext& ctx, const std::vector<Tile>& tiles,
           const std::vector<std::vector<int>>& device_tiles, FrameBuffers& out,
           FrameCounters& counters, std::vector<Real>& screen) {
    using Km = KernelMath<Real>;
    const PrayTet* tets = ctx.mesh->tets.data();
    // Cell data: a scalar per tet, constant on it (null for point data).
    const float* cell_s = ctx.mesh->tet_scalar.empty() ? nullptr : ctx.mesh->tet_scalar.data();
    const typename Km::Params params = traverse_params<Real>(ctx);
    const typename Km::Optics optics =
        Km::params_optics(&params, ctx.tf.data(), ctx.preintegration.data());
    const typename Km::Lens lens = Km::params_lens(&params);
    if constexpr (std::is_same_v<Real, float>) {
      // The lanes read the vertices' scalars: cell data walks one ray at a time.
      if (lanes_ && !cell_s && ray_lanes_cover(params.integrator, params.traversal)) {
        LaneFrame frame;
        frame.tets = tets;
        frame.tf = ctx.tf.data();
        frame.params = params;
        render_tile_batches_on_threads<float>(
            ctx, tiles, device_tiles, out, counters, screen,
            [&](const RayTask<float>* rays, int n, RayResult<float>* results) {
              LaneFrame f = frame;
              f.sv = screen.data();  // filled by the frame's geometry, before any tile
              trace_ray_lanes(f, rays, n, results);
            });
        return;
      }
    }
    render_tiles_on_threads<Real>(
        ctx, tiles, device_tiles, out, counters, screen,
        [&](const int32_t* entries, int count, Real px, Real py) {
          typename Km::Accum acc = Km::accum_init();
          RayResult<Real> r;
          r.status = Km::trace(tets, screen.data(), cell_s, entries, count, px, py, &optics, &lens,
                               params.traversal, params.cutoff, params.step_cap, &acc, &r.steps,
                               &r.path, &r.last_entry, &r.path_before_last);
          r.r = acc.r, r.g = acc.g, r.b = acc.b, r.a = Real(1) - acc.t;
          r.cheap_pieces = acc.cheap_pieces;
          r.exact_pieces = acc.exact_pieces;
          r.error_bound = acc.err;
          return r;
        });
  }

  int threads_;
  bool lanes_;
  std::vector<float> screen_f_;
  std::vector<double> screen_d_;
};

}  // namespace

std::unique_ptr<Backend> make_cpu_backend(int threads, bool lanes) {
  if (threads <= 0) threads = usable_cpus();
  return std::make_unique<CpuBackend>(threads, lanes);
}

std::unique_ptr<Backend> make_cpu_backend(int threads) {
  return make_cpu_backend(threads, true);
}

}  // namespace pray
