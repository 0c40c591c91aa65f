#include "app/frame_loop.h"

#include <optional>
#include <stdexcept>

#include "io/legend.h"
#include "mesh/mesh_codec.h"
#include "schedule/schedule.h"
#include "util/error.h"
#include "util/log.h"
#include "util/timer.h"

namespace pray {
namespace {

// Lost rays (entered the mesh, stopped for any other reason than leaving it
// or the opacity cut-off) are never silent: a warning even under --quiet,
// and with --strict the run ends before the frame is written.
void check_lost_rays(const RenderOptions& o, int f, int64_t lost) {
  if (lost == 0) return;
  const std::string line = "frame " + std::to_string(f) + ": " + std::to_string(lost) +
                           " lost ray(s): the picture may be wrong where they stopped (pray info "
                           "counts folded and non-manifold cells)";
  if (o.strict) throw std::runtime_error(line + " (--strict)");
  log_warning(line);
}

// Each device's throughput in a frame: the measured cost of its tiles (the
// units the LPT balances: steps plus one a pixel) a millisecond of its
// render time, normalised over every device of every rank at once.
std::vector<double> measured_weights(const FramePlan& plan, const FrameObservation& seen,
                                     const FrameCounters& counters) {
  const std::vector<double> work = device_loads(plan.assignment, seen.measured_costs);
  std::vector<double> ms(work.size(), 0.0);
  for (const auto& d : counters.devices)
    if (d.device >= 0 && size_t(d.device) < ms.size()) ms[size_t(d.device)] = d.render_ms;
  return throughput_weights(work, ms);
}

}  // namespace

PlannerOptions planner_options(const RenderOptions& o) {
  PlannerOptions po;
  po.adaptive = o.regular_tiles == 0;
  po.regular_n = o.regular_tiles;
  po.p = o.p;
  po.assignment = o.assign;
  po.seed = o.seed;
  po.measure = o.cost;
  if (!o.warp_estimate) po.warp_points = 0;
  po.virtual_devices = o.virtual_devices;
  po.lag = o.pipeline ? 2 : 1;
  return po;
}

void check_device_weights(const RenderOptions& o, int devices) {
  if (o.device_weights == DeviceWeighting::Given && o.given_weights.size() != size_t(devices))
    throw InputError("--device-weights: " + std::to_string(o.given_weights.size()) +
                     " speeds for " + std::to_string(devices) + " devices");
}

FrameLoop::FrameLoop(const RenderOptions& o, RenderSetup& setup, FrameExecutor& executor,
                     SeriesSource* series, Watchdog* watchdog)
    : o_(o),
      setup_(setup),
      executor_(executor),
      series_(series),
      watchdog_(watchdog),
      planner_(planner_options(o)) {
  check_device_weights(o, executor.devices());
  if (o.device_weights == DeviceWeighting::Given) weights_ = o.given_weights;
  rendering_->ctx = setup.ctx;
  if (o.pipeline) ahead_->ctx = setup.ctx;
}

std::vector<FrameStats> FrameLoop::run(const FrameSink& sink) {
  std::vector<FrameStats> stats;
  for (int f = 0; f < o_.frames; ++f) {
    stats.push_back(render(f));
    emit(sink, stats.back());
  }
  return stats;
}

FrameStats FrameLoop::render_frame(int f, const FrameSink& sink) {
  FrameStats fs = render(f);
  emit(sink, fs);
  return fs;
}

void FrameLoop::emit(const FrameSink& sink, const FrameStats& fs) {
  if (!sink) return;
  if (!setup_.legend) return sink(buffers_.image, fs);
  Image with_legend = buffers_.image;  // the buffers stay the frame's pixels
  draw_legend(with_legend, *setup_.legend);
  sink(with_legend, fs);
}

void FrameLoop::plan(PlannedFrame& frame, int f) {
  frame.index = f;
  Camera& camera = frame.ctx.camera;
  camera = frame_camera(o_, setup_, f, &frame.view);
  frame.ctx.mesh = frame_mesh(*setup_.base, camera, frame.clipped);
  frame.plan = &planner_.plan(camera.width, camera.height, executor_.devices(), weights_, &camera,
                              frame.ctx.mesh);
  frame.ctx.quadtree = frame.plan->decomposition ? &frame.plan->quadtree : nullptr;
}

FrameLoop::PlannedFrame& FrameLoop::planned(int f) {
  if (ahead_->index == f) {
    std::swap(rendering_, ahead_);
  } else {
    if (series_) rendering_->ctx = setup_.ctx;  // the series' frame may have a context of its own
    plan(*rendering_, f);
    rendering_->planned_ahead = false;
  }
  return *rendering_;
}

void FrameLoop::prepare_view(const FrameContext& from, int to) {
  if (!series_ && to < o_.frames && from.mesh == setup_.base)
    planner_.prepare(from.camera, frame_camera(o_, setup_, to), setup_.base, from.camera.width,
                     from.camera.height, executor_.devices());
}

PlanAhead FrameLoop::plan_ahead(int f) {
  if (!o_.pipeline || f < 1 || f + 1 >= o_.frames) return {};
  return [this, f]() -> std::optional<AheadFrame> {
    plan(*ahead_, f + 1);
    ahead_->planned_ahead = true;
    prepare_view(rendering_->ctx, f + 2);  // the next plan ahead: frame f+2 from frame f's costs
    return AheadFrame{&ahead_->ctx, f + 1, ahead_->plan};
  };
}

FrameStats FrameLoop::render(int f) {
  const auto t_frame = Clock::now();
  std::optional<SeriesFrameStats> series_stats;
  if (series_) series_stats = next_series_mesh(o_, setup_, *series_, f);
  if (series_ && f > 0 && setup_.share_series_meshes)
    executor_.share_mesh(encode_mesh(setup_.mesh));
  PlannedFrame& frame = planned(f);

  // The next plan's view of the screen worked out on a thread of its own
  // while this frame renders; with --pipeline the first plan ahead's too
  // (frame 2 from frame 0's costs).
  if (!o_.pipeline || f == 0) prepare_view(frame.ctx, f + 1);
  if (o_.pipeline && f == 0) prepare_view(frame.ctx, 2);
  FrameCounters counters;
  ExchangeTimes exchange;
  if (watchdog_) watchdog_->arm("frame " + std::to_string(f) + ": the render");
  executor_.render(frame.ctx, f, *frame.plan, buffers_, cells_, counters, exchange, plan_ahead(f));
  if (watchdog_) watchdog_->disarm();
  // The planning the frame's devices waited for: all of it when planned
  // between frames, the part past the frame before's render when planned
  // while it rendered (--pipeline).
  const double plan_critical = frame.planned_ahead
                                   ? ahead_late_
                                   : frame.plan->decomposition_ms + frame.plan->distribution_ms;
  ahead_late_ = exchange.plan_ahead_late;
  check_lost_rays(o_, f, counters.lost_rays);

  const auto t_observe = Clock::now();
  const FrameObservation seen = observe(frame, counters);
  FrameStats fs = frame_stats(frame, seen, std::move(counters), exchange);
  fs.observe_ms = ms_since(t_observe);
  fs.plan_critical_ms = plan_critical;
  fs.series = std::move(series_stats);
  fs.total_ms = ms_since(t_frame);
  return fs;
}

FrameObservation FrameLoop::observe(const PlannedFrame& frame, const FrameCounters& counters) {
  const FrameObservation seen = planner_.observe(cells_);
  if (o_.device_weights == DeviceWeighting::Measured)
    weights_ = blend_weights(weights_, measured_weights(*frame.plan, seen, counters));
  return seen;
}

FrameStats FrameLoop::frame_stats(const PlannedFrame& frame, const FrameObservation& seen,
                                  FrameCounters counters, const ExchangeTimes& exchange) const {
  const FramePlan& plan = *frame.plan;
  FrameStats fs;
  fs.index = frame.index;
  fs.angles = frame.ctx.camera.angles;
  fs.width = frame.ctx.camera.width;
  fs.height = frame.ctx.camera.height;
  fs.plan = plan_stats(plan);
  fs.seen = seen;
  const auto loads = device_loads(plan.assignment, plan.costs);
  for (size_t d = 0; d < counters.devices.size(); ++d)
    counters.devices[d].estimated_cost = d < loads.size() ? loads[d] : 0;
  fs.counters = std::move(counters);
  fs.exchange = exchange;
  fs.pipelined = o_.pipeline;
  fs.integrator_mix = o_.integrator.kind == PRAY_INTEGRATOR_AUTO;
  // auto and exact bound each pixel's error on cpu and opencl; the others
  // have no bound.
  fs.error_bounded =
      o_.backend != BackendChoice::Reference &&
      (o_.integrator.kind == PRAY_INTEGRATOR_AUTO || o_.integrator.kind == PRAY_INTEGRATOR_EXACT);
  if (o_.camera.any()) fs.camera = frame.view;
  if (o_.stats_tiles) fs.tile_list = tile_stats(plan, seen);
  return fs;
}

nlohmann::json run_stats_json(const RenderOptions& o, const RenderSetup& setup,
                              const FrameExecutor& executor,
                              const std::vector<FrameStats>& frames) {
  nlohmann::json config = o.config_json(setup.backend->name());
  config["path"] = path_json(setup.path);
  config["backend_devices"] = nlohmann::json::array();
  for (int d = 0; d < executor.devices(); ++d)
    config["backend_devices"].push_back(executor.device_name(d));
  config["ranks"] = executor.ranks();
  config["load_ms"] = setup.load_ms;
  config["opacity_unit_distance"] = setup.opacity_unit;
  nlohmann::json j = stats_json(config, setup.mesh, frames);
  j["mesh"]["culling"] = cull_json(setup.cull, setup.mesh);
  return j;
}

}  // namespace pray
