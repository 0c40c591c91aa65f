#include "app/library.h"

#include <initializer_list>

#include "app/render_steps.h"
#include "cluster/executor.h"
#include "plan/frame_planner.h"
#include "render/frame_context.h"
#include "render/projection.h"
#include "util/error.h"
#include "util/timer.h"

namespace pray {
namespace {

// The options a frame context, backend and plan are made from: all but the
// view and what only the CLI's outputs read.
nlohmann::json setup_key(const RenderOptions& o) {
  nlohmann::json key = o.config_json("");
  for (const char* view : {"rotate", "camera", "frames", "stride", "out", "half", "stats",
                           "stats_tiles", "timeout", "strict"})
    key.erase(view);
  return key;
}

}  // namespace

struct MeshRenderer::State {
  render_steps::Setup setup;
  bool prepared = false;
  nlohmann::json key;
  RenderOptions options;  // of the last frame, devices the backend's
  std::unique_ptr<LocalExecutor> executor;
  std::unique_ptr<FramePlanner> planner;
  std::vector<double> weights;
  FrameBuffers buffers;
  std::vector<float> entry_depth, last_depth;
  std::vector<FrameStats> last;  // the last frame's, or none
  int setups = 0;
};

MeshRenderer::MeshRenderer(TetMesh mesh) : state_(std::make_unique<State>()) {
  state_->setup.mesh = std::move(mesh);
}

MeshRenderer::~MeshRenderer() = default;

const TetMesh& MeshRenderer::mesh() const {
  return state_->setup.mesh;
}

void MeshRenderer::change_mesh(const std::function<bool(TetMesh&)>& change) {
  State& st = *state_;
  bool built = true;
  try {
    built = change(st.setup.mesh);
  } catch (...) {
    st.prepared = false;  // the mesh may be half changed: start over
    throw;
  }
  if (st.prepared) render_steps::remake_context(st.options, st.setup, built);
}

Image MeshRenderer::render(const RenderOptions& given, int frame, const CancelFlag* cancel) {
  using namespace render_steps;
  State& st = *state_;
  Setup& s = st.setup;
  RenderOptions o = given;
  validate(o);
  if (frame < 0 || frame >= 100000) throw InputError("frame: must lie in [0, 100000)");
  const nlohmann::json key = setup_key(o);
  try {
    if (!st.prepared || key != st.key) {
      st.prepared = false;
      st.last.clear();
      st.executor.reset();  // it holds the backend that prepare replaces
      prepare(o, s);
      check_frame_memory(o, s);
      st.executor = std::make_unique<LocalExecutor>(*s.backend);
      st.planner = std::make_unique<FramePlanner>(planner_options(o));
      st.weights.clear();
      if (o.device_weights == DeviceWeighting::Given) {
        if (o.given_weights.size() != size_t(st.executor->devices()))
          throw InputError("--device-weights: " + std::to_string(o.given_weights.size()) +
                           " speeds for " + std::to_string(st.executor->devices()) + " devices");
        st.weights = o.given_weights;
      }
      st.key = key;
      st.prepared = true;
      ++st.setups;
    } else if (o.camera.any()) {
      s.view = resolve_camera(o.camera, s.mesh, o.width, o.height);
    }
    o.devices = s.backend->device_count();
    st.options = o;

    // A frame of frame_loop (render_command.cpp), in one process, not pipelined.
    const auto t_frame = Clock::now();
    FrameContext& ctx = s.ctx;
    ViewCamera view;
    ctx.camera = frame_camera(o, s, frame, &view);
    ctx.mesh = frame_mesh(*s.base, ctx.camera, s.clipped);
    const auto newly_seen = [mesh = ctx.mesh](const Camera& last, const Camera& now,
                                              std::vector<uint8_t>& out, std::vector<float>& path) {
      visible_pixels(*mesh, last, now, out, &path);
    };
    LocalExecutor& executor = *st.executor;
    const FramePlan& plan = st.planner->plan(o.width, o.height, executor.devices(), st.weights,
                                             &ctx.camera, newly_seen);
    ctx.quadtree = plan.decomposition ? &plan.quadtree : nullptr;
    st.buffers.resize(o.width, o.height);
    FrameCounters counters;
    ExchangeTimes exchange;
    ctx.cancel = cancel;
    executor.render(ctx, frame, plan, st.buffers, counters, exchange, {});
    ctx.cancel = nullptr;
    check_lost_rays(o, frame, counters.lost_rays);

    const auto t_observe = Clock::now();
    const bool warp = planner_options(o).warps(executor.devices());
    const FrameObservation seen =
        st.planner->observe(measured(st.buffers, ctx, warp, st.entry_depth, st.last_depth),
                            ctx.camera.pixels_per_unit());
    if (o.device_weights == DeviceWeighting::Measured)
      st.weights = measured_weights(plan, seen, counters);
    FrameStats fs = collect_frame_stats(o, frame, ctx.camera, plan, seen, counters, exchange);
    if (o.camera.any()) fs.extra["camera"] = camera_json(view);
    fs.extra["observe_ms"] = ms_since(t_observe);
    fs.times.total = ms_since(t_frame);
    st.last.assign(1, std::move(fs));
    return std::move(st.buffers.image);
  } catch (...) {
    s.ctx.cancel = nullptr;
    st.prepared = false;  // a frame that stopped half-way: the next one starts over
    throw;
  }
}

int MeshRenderer::setups() const { return state_->setups; }

nlohmann::json MeshRenderer::last_stats() const {
  const State& st = *state_;
  if (st.last.empty() || !st.executor) return nullptr;
  return render_steps::stats_document(st.options, st.setup, *st.executor, st.last);
}

}  // namespace pray
