#include "app/renderer.h"

#include <stdexcept>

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

Renderer::Renderer(TetMesh mesh)
    : options_(std::make_unique<RenderOptions>()), setup_(std::make_unique<RenderSetup>()) {
  setup_->mesh = std::move(mesh);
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

void Renderer::reset(RenderOptions options) {
  loop_.reset();
  executor_.reset();  // it drives the backend the setup replaces
  watchdog_.reset();
  *options_ = std::move(options);
  validate_rendering(*options_);
  const auto t0 = Clock::now();
  start();
  setup_->ctx.cancel = cancel_;
  setup_->load_ms = ms_since(t0);
}

void Renderer::check_set_up() const {
  if (!executor_) throw std::logic_error("Renderer: not set up (reset() did not finish)");
}

FrameStats Renderer::render_frame(int f, const FrameSink& sink) {
  check_set_up();
  if (!loop_)
    loop_ = std::make_unique<FrameLoop>(*options_, *setup_, *executor_, nullptr, watchdog_.get());
  return loop_->render_frame(f, sink);
}

void Renderer::set_view(const RenderOptions& view) {
  check_set_up();
  RenderOptions& o = *options_;
  o.rotate = view.rotate;
  o.stride = view.stride;
  o.camera_file = view.camera_file;
  o.camera = view.camera;
  validate_rendering(o);
  if (o.camera.any())
    setup_->view =
        resolve_camera(o.camera, setup_->mesh, setup_->ctx.camera.width, setup_->ctx.camera.height);
}

void Renderer::mesh_changed(bool built) {
  if (!executor_) return;  // set up later, for the mesh as it is then
  remake_context(*options_, *setup_, built);
  setup_->ctx.cancel = cancel_;
  if (built) loop_.reset();  // its frames' contexts are the old mesh's
}

void Renderer::set_cancel(const CancelFlag* cancel) {
  cancel_ = cancel;
  setup_->ctx.cancel = cancel;
  loop_.reset();  // its frames copied the context
}

std::vector<FrameStats> Renderer::render(const FrameSink& sink) {
  check_set_up();
  // A time series' frames left the last file's mesh: frame 0's again.
  if (series_ && rendered_) remake_context(*options_, *setup_, series_->load(0, setup_->mesh));
  rendered_ = true;
  FrameLoop loop(*options_, *setup_, *executor_, series_ ? &*series_ : nullptr, watchdog_.get());
  return loop.run(sink);
}

nlohmann::json Renderer::stats_json(const std::vector<FrameStats>& frames) const {
  check_set_up();
  return run_stats_json(*options_, *setup_, *executor_, frames);
}

}  // namespace pray
