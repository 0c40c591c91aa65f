#include "app/renderer.h"

#include "mesh/series.h"
#include "util/timer.h"

namespace pray {

Renderer::Renderer(TetMesh mesh, RenderOptions options)
    : options_(std::make_unique<RenderOptions>(std::move(options))),
      setup_(std::make_unique<RenderSetup>()) {
  validate_rendering(*options_);
  const auto t0 = Clock::now();
  setup_->mesh = std::move(mesh);
  start();
  setup_->load_ms = ms_since(t0);
}

Renderer::Renderer(RenderOptions options)
    : options_(std::make_unique<RenderOptions>(std::move(options))),
      setup_(std::make_unique<RenderSetup>()) {
  RenderOptions& o = *options_;
  validate(o);
  const auto t0 = Clock::now();
  if (!o.mesh_path.empty() && is_mesh_series(o.mesh_path)) {
    open_series(o, series_);
    series_->load(0, setup_->mesh);
  } else {
    setup_->mesh = load_mesh(o);
  }
  start();
  setup_->load_ms = ms_since(t0);
}

Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

void Renderer::start() {
  RenderOptions& o = *options_;
  prepare(o, *setup_);
  check_frame_memory(o, *setup_);
  o.devices = setup_->backend->device_count();
  executor_ = std::make_unique<LocalExecutor>(*setup_->backend);
  check_device_weights(o, executor_->devices());
  // One process has no receive timeouts: a device whose queue hangs would
  // hang the run.  OpenCL is watched always, other backends when asked.
  if (o.timeout_given || setup_->backend->name() == "opencl")
    watchdog_ = std::make_unique<Watchdog>(o.timeout);
}

std::vector<FrameStats> Renderer::render(const FrameSink& sink) {
  // A time series' frames left the last file's mesh: frame 0's again.
  if (series_ && rendered_) remake_context(*options_, *setup_, series_->load(0, setup_->mesh));
  rendered_ = true;
  FrameLoop loop(*options_, *setup_, *executor_, series_ ? &*series_ : nullptr, watchdog_.get());
  return loop.run(sink);
}

nlohmann::json Renderer::stats_json(const std::vector<FrameStats>& frames) const {
  return run_stats_json(*options_, *setup_, *executor_, frames);
}

}  // namespace pray
