// host/app/render_command.cpp — `pray render`: load, then per frame
// camera -> plan -> render -> observe -> write, and the statistics.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <sstream>

#include "app/commands.h"
#include "app/frame_writer.h"
#include "app/outputs.h"
#include "app/progress.h"
#include "app/series_source.h"
#include "app/stats.h"
#include "cluster/executor.h"
#include "cluster/span_codec.h"
#include "io/image.h"
#include "mesh/loaders.h"
#include "mesh/mesh_codec.h"
#include "mesh/scenes.h"
#include "mesh/series.h"
#include "optics/transfer_function.h"
#include "plan/frame_planner.h"
#include "render/backend.h"
#include "render/calibration.h"
#include "render/frame_context.h"
#include "render/projection.h"
#include "render/render_memory.h"
#include "schedule/schedule.h"
#include "util/error.h"
#include "util/log.h"
#include "util/memory.h"
#include "util/timer.h"
#include "util/watchdog.h"
#include "util/wire.h"

#ifdef PRAY_WITH_MPI
#include "cluster/mpi_session.h"
#endif

namespace pray {
namespace {

OpenClOptions opencl_options(const RenderOptions& o, bool lanes) {
  OpenClOptions cl;
  cl.devices = o.devices;
  cl.precision = o.precision;
  cl.vector_lanes = lanes;
  if (const char* extra = std::getenv("PRAY_OPENCL_BUILD_OPTIONS")) cl.extra_build_options = extra;
  return cl;
}

// Whether the lanes kernel covers these frames (else the opencl backend
// walks one ray a work-item whatever its variant): float, the watertight
// walk, the constant or auto integrator, point data.
bool lanes_apply(const RenderOptions& o, const TetMesh& mesh) {
  return o.precision == Precision::Float && o.traversal == PRAY_TRAVERSAL_WATERTIGHT &&
         (o.integrator.kind == PRAY_INTEGRATOR_AUTO ||
          o.integrator.kind == PRAY_INTEGRATOR_CONSTANT) &&
         mesh.tet_scalar.empty();
}

// The paths --backend and --variant leave open, fastest first where known.
std::vector<PathCandidate> path_candidates(const RenderOptions& o, const TetMesh& mesh) {
  std::vector<PathCandidate> c;
  const bool any_backend = o.backend == BackendChoice::Auto;
  const bool any_variant = o.variant == KernelVariant::Auto;
  if (o.backend == BackendChoice::Reference)
    return {{"reference", [&] { return make_reference_backend(o.devices); }}};
  if ((any_backend && any_variant) || o.backend == BackendChoice::Cpu)
    c.push_back({"cpu", [&] { return make_cpu_backend(o.devices); }});
  if (any_backend || o.backend == BackendChoice::OpenCl) {
    const bool lanes_here = lanes_apply(o, mesh);
    // opencl's default variant is lanes: asked for explicitly, it is not
    // raced.
    const bool race_variants = any_backend && any_variant && lanes_here;
    if (o.variant == KernelVariant::Lanes || (any_variant && lanes_here))
      c.push_back({"opencl-lanes", [&] { return make_opencl_backend(opencl_options(o, true)); }});
    if (o.variant == KernelVariant::Ray || race_variants || (any_variant && !lanes_here))
      c.push_back({"opencl-ray", [&] { return make_opencl_backend(opencl_options(o, false)); }});
  }
  return c;
}

// --backend auto: the fastest path here (render/calibration.h), raced on the
// first frame's sample once and cached; opencl that cannot run here leaves
// the cpu backend with one warning.  An explicit --backend opencl without a
// platform is bad input (exit 2); kernels that fail to build always fall
// back to cpu with one warning.
PathChoice select_backend(const RenderOptions& o, const FrameContext& first_frame) {
  const std::vector<PathCandidate> candidates = path_candidates(o, *first_frame.mesh);
  const bool raced = candidates.size() > 1;
  try {
    PathChoice p = choose_path(first_frame, o.devices, candidates, !o.calibrate);
    if (!raced) p.source = "asked";
    for (const auto& why : p.left_out)
      if (p.chosen == "cpu" && why.rfind("opencl", 0) == 0) {
        log_warning(why.substr(why.find(": ") + 2) + "; using the cpu backend");
        break;
      }
    return p;
  } catch (const BackendUnavailable& e) {
    if (o.backend == BackendChoice::OpenCl && e.reason() == BackendUnavailable::Reason::NoPlatform)
      throw InputError(std::string("--backend opencl: ") + e.what());
    log_warning(std::string(e.what()) + "; using the cpu backend");
  }
  PathChoice p;
  p.backend = make_cpu_backend(o.devices);
  p.chosen = "cpu";
  p.source = "fallback";
  return p;
}

void make_parent(const std::string& path) {
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
}

// Lost rays (SPEC.md: entered the mesh, stopped for any other reason than
// leaving it or the opacity cut-off) are never silent: a warning even under
// --quiet, and with --strict the run ends before the frame is written.
void check_lost_rays(const RenderOptions& o, int f, int64_t lost) {
  if (lost == 0) return;
  const std::string line = "frame " + std::to_string(f) + ": " + std::to_string(lost) +
                           " lost ray(s): the picture may be wrong where they stopped (pray info "
                           "counts folded and non-manifold cells)";
  if (o.strict) throw std::runtime_error(line + " (--strict)");
  log_warning(line);
}

// Everything a rank needs before its first frame.
struct Setup {
  TetMesh mesh;    // as loaded
  TetMesh walked;  // the tets the transfer function can see (--cull on), else empty
  CullReport cull;
  TransferFunction tf;
  std::unique_ptr<Backend> backend;
  PathChoice path;  // how the backend was chosen (its rates when raced); backend moved out
  FrameContext ctx;
  const TetMesh* base = nullptr;  // what frames walk (walked or mesh) before a near plane
  TetMesh clipped;                // the frame's part beyond the near plane (render/frame_context.h)
  ViewCamera view;                // with a camera (--camera*): frame 0's, resolved for the mesh
  double load_ms = 0;
  bool share_series_meshes = false;  // cluster: ranks that cannot read a time series get its meshes
};

// Frame f's camera: the fit at --rotate plus f strides about y (eq. 3.4), or
// the explicit camera orbited f strides about its view up.  `view`, when
// given, gets the latter's vtkCamera.
Camera frame_camera(const RenderOptions& o, const Setup& s, int f, ViewCamera* view = nullptr) {
  if (!o.camera.any()) {
    const ViewAngles angles{o.rotate.rx, o.rotate.ry + f * o.stride, o.rotate.rz};
    return fit_camera(s.mesh, angles, o.width, o.height);
  }
  const ViewCamera v = orbit(s.view, f * o.stride);
  Camera c = view_camera(v, o.width, o.height);
  c.angles = {0, f * o.stride, 0};  // stats.json: the orbit so far
  if (view) *view = v;
  return c;
}

FieldRequest field_request(const RenderOptions& o) {
  FieldRequest field;
  field.name = o.field;
  field.cell_to_point = o.cell_to_point;
  return field;
}

// The mesh of a loaded file or scene, refusing first what cannot fit in memory.
TetMesh build_loaded(const RenderOptions& o, RawMesh raw) {
  check_build_memory(raw);
  BuildOptions build{o.repair, false};
  build.has_range = o.has_range;
  build.range_lo = o.range_lo, build.range_hi = o.range_hi;
  return build_mesh(std::move(raw), build);
}

// Loads and builds the mesh, refusing before each step what cannot fit in
// memory (host/util/memory.h; load_mesh_file checks the file and its parse).
TetMesh load_mesh(const RenderOptions& o) {
  return build_loaded(
      o, o.scene.empty() ? load_mesh_file(o.mesh_path, field_request(o)) : make_scene(o.scene));
}

// The frame and the devices' working sets for this mesh and backend.
void check_frame_memory(const RenderOptions& o, const Setup& s) {
  RenderShape shape;
  shape.width = o.width;
  shape.height = o.height;
  shape.devices = s.backend->device_count();
  const TetMesh& walked = *s.ctx.mesh;
  shape.vertices = int64_t(walked.vertices.size());
  shape.tets = int64_t(walked.tets.size());
  shape.external_faces = int64_t(walked.external_faces.size());
  shape.double_precision = o.precision == Precision::Double;
  shape.opencl = s.backend->name() == "opencl";
  shape.project_all = o.projection == ProjectionScheme::All;
  check_render_memory(shape, s.mesh.source, available_memory());
}

FrameSettings frame_settings(const RenderOptions& o) {
  FrameSettings f;
  f.density = o.density;
  f.integrator = o.integrator;
  f.traversal = o.traversal;
  f.precision = o.precision;
  f.projection = o.projection;
  f.cutoff = o.cutoff;
  f.step_cap = o.step_cap;
  return f;
}

// The walked sub-mesh (render/frame_context.h), timed, into `walked`; the
// mesh the frames walk: `walked`, or `mesh` itself when every tet is visible.
const TetMesh* cull_invisible(const TetMesh& mesh, const FrameContext& ctx, TetMesh& walked,
                              CullReport& report) {
  const auto t0 = Clock::now();
  std::optional<TetMesh> visible = visible_submesh(mesh, ctx);
  if (visible)
    walked = std::move(*visible);
  else
    walked = TetMesh{};
  const TetMesh& w = visible ? walked : mesh;
  report.enabled = true;
  report.visible_tets = int64_t(w.tets.size());
  report.boundary_faces = int64_t(w.external_faces.size());
  report.build_ms = ms_since(t0);
  return &w;
}

// Transfer function, frame context and backend for a loaded mesh (the
// backend raced on the first frame's view).
void prepare(const RenderOptions& o, Setup& s) {
  s.tf = load_transfer_function(o.tf);
  s.ctx = make_frame_context(s.mesh, s.tf, frame_settings(o));
  if (o.cull) {
    s.ctx.mesh = cull_invisible(s.mesh, s.ctx, s.walked, s.cull);
  }
  s.base = s.ctx.mesh;
  if (o.camera.any()) {
    s.view = resolve_camera(o.camera, s.mesh, o.width, o.height);
    for (int f = 0; f < o.frames; ++f) frame_camera(o, s, f);  // every frame's, before any work
  }
  s.ctx.camera = frame_camera(o, s, 0);
  s.ctx.mesh = frame_mesh(*s.base, s.ctx.camera, s.clipped);
  s.path = select_backend(o, s.ctx);
  s.backend = std::move(s.path.backend);
}

// stats.json's account of the path: which, why, and the race's rates.
nlohmann::json path_json(const PathChoice& p) {
  nlohmann::json rates = nlohmann::json::array();
  for (const auto& r : p.rates)
    rates.push_back({{"name", r.name}, {"msteps_per_s", r.msteps_per_s}, {"sample_ms", r.ms}});
  return {{"chosen", p.chosen},
          {"source", p.source},
          {"rates", rates},
          {"left_out", p.left_out},
          {"race_ms", p.race_ms}};
}

// "cpu (raced: cpu 31.2, opencl-lanes 14.0, opencl-ray 17.3 Msteps/s)"
std::string path_summary(const PathChoice& p) {
  std::string s = p.chosen;
  if (p.rates.empty()) return s + " (" + p.source + ")";
  s += std::string(" (") + (p.source == "cached" ? "cached race" : "raced") + ":";
  for (size_t i = 0; i < p.rates.size(); ++i) {
    char rate[32];
    std::snprintf(rate, sizeof rate, "%.1f", p.rates[i].msteps_per_s);
    s += std::string(i ? ", " : " ") + p.rates[i].name + " " + rate;
  }
  return s + " Msteps/s)";
}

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

// What the planner learns from a frame: its per-pixel costs and, for the
// warped estimate, its camera and the depths where its rays entered.
// The depths only when the planner will warp (it balances several devices).
MeasuredFrame measured(const FrameBuffers& b, const FrameContext& ctx, bool warp,
                       std::vector<float>& depth, std::vector<float>& last_depth) {
  if (!warp) return {b.image.width, b.image.height, b.steps.data(), b.path.data(), b.status.data()};
  entry_depths(*ctx.mesh, ctx.camera, b.entry, depth, &b.last_entry, &last_depth);
  return {b.image.width, b.image.height,    b.steps.data(),
          b.path.data(), b.status.data(),   &ctx.camera,
          depth.data(),  last_depth.data(), b.path_before_last.data()};
}

// stats.json's record of frame f: what the plan chose, what the frame
// measured, what the exchange cost, per device and in total.
FrameStats collect_frame_stats(const RenderOptions& o, int f, const Camera& camera,
                               const FramePlan& plan, const FrameObservation& seen,
                               FrameCounters counters, const ExchangeTimes& exchange) {
  FrameStats fs;
  fs.index = f;
  fs.angles = camera.angles;
  fs.width = o.width;
  fs.height = o.height;
  fs.tiles = int(plan.tiles.size());
  fs.quadtree_height = plan.quadtree_height;
  fs.critical_w = plan.critical_w;
  fs.extra["critical_rounds"] = plan.rounds;

  fs.estimate_error = seen.estimate_error;
  fs.tile_cost_stddev_vs_regular32 = seen.tile_cost_stddev_vs_regular32;
  fs.virtual_load_imbalance = seen.virtual_load_imbalance;
  if (!seen.virtual_loads.empty()) {
    fs.extra["virtual_device_loads"] = seen.virtual_loads;
    fs.extra["virtual_device_pixels"] = seen.virtual_pixels;
  }

  fs.times.decomposition = plan.decomposition_ms;
  fs.times.distribution = plan.distribution_ms + exchange.distribution;
  fs.times.rotation = counters.rotation_ms;
  fs.times.projection = counters.projection_ms;
  fs.times.render = counters.render_ms;
  fs.times.encode = exchange.encode;
  fs.times.send = exchange.send;
  fs.times.merge = exchange.merge;
  fs.message_bytes = exchange.message_bytes;
  fs.raw_bytes = exchange.raw_bytes;
  fs.extra["steps_per_second"] =
      fs.times.render > 0 ? double(counters.steps) / (fs.times.render / 1e3) : 0.0;

  fs.extra["entries"] = counters.entries;
  fs.extra["split_regions"] = counters.split_regions;
  if (exchange.message_chunks) fs.extra["message_chunks"] = *exchange.message_chunks;
  if (exchange.merged_while_rendering)
    fs.extra["merged_while_rendering"] = *exchange.merged_while_rendering;
  if (!exchange.ranks.empty()) {
    nlohmann::json ranks = nlohmann::json::array();
    for (size_t r = 0; r < exchange.ranks.size(); ++r) {
      const RankPhases& p = exchange.ranks[r];
      ranks.push_back({{"rank", r},
                       {"wait_ms", p.wait_ms},
                       {"render_ms", p.render_ms},
                       {"encode_ms", p.encode_ms},
                       {"send_ms", p.send_ms}});
    }
    fs.extra["ranks"] = std::move(ranks);
  }

  fs.rays = counters.rays;
  fs.steps = counters.steps;
  fs.lost_rays = counters.lost_rays;
  fs.degenerate_rays = counters.degenerate_rays;
  fs.terminated_rays = counters.terminated_rays;
  if (o.integrator.kind == PRAY_INTEGRATOR_AUTO)
    fs.extra["integration"] = {{"midpoint_pieces", counters.cheap_pieces},
                               {"exact_pieces", counters.exact_pieces}};
  // The largest pixel error bound reached (docs/accuracy.md, "The per-pixel
  // tolerance"): auto and exact on cpu and opencl; the others have none.
  const bool bounded =
      o.backend != BackendChoice::Reference &&
      (o.integrator.kind == PRAY_INTEGRATOR_AUTO || o.integrator.kind == PRAY_INTEGRATOR_EXACT);
  fs.extra["pixel_error_bound"] =
      bounded ? nlohmann::json(counters.error_bound) : nlohmann::json(nullptr);

  const auto loads = device_loads(plan.assignment, plan.costs);
  std::vector<double> device_ms;
  for (size_t d = 0; d < counters.devices.size(); ++d) {
    counters.devices[d].estimated_cost = d < loads.size() ? loads[d] : 0;
    device_ms.push_back(counters.devices[d].render_ms);
  }
  fs.load_imbalance = load_imbalance(device_ms);
  fs.devices = std::move(counters.devices);

  if (o.stats_tiles) {
    std::vector<int> device_of(plan.tiles.size(), -1);
    for (size_t d = 0; d < plan.assignment.size(); ++d)
      for (const int t : plan.assignment[d]) device_of[size_t(t)] = int(d);
    nlohmann::json list = nlohmann::json::array();
    for (size_t t = 0; t < plan.tiles.size(); ++t) {
      const Tile& r = plan.tiles[t];
      list.push_back({{"rect", {r.x0, r.y0, r.x1, r.y1}},
                      {"device", device_of[t]},
                      {"estimated_cost", plan.costs[t]},
                      {"measured_cost", seen.measured_costs[t]}});
    }
    fs.extra["tile_list"] = list;
  }
  return fs;
}

// Writes frame f's image; its time is reported apart (write_ms), so that
// times_ms.total compares across outputs.
void write_frame(const RenderOptions& o, int f, const Image& image) {
  WriteOptions wo;
  wo.background = o.background;
  wo.half = o.half;
  write_image(frame_output(o, f), image, wo);
}

void write_stats(const RenderOptions& o, const Setup& setup, FrameExecutor& executor,
                 const std::vector<FrameStats>& stats) {
  if (o.stats.empty()) return;
  nlohmann::json config = o.config_json(setup.backend->name());
  config["path"] = path_json(setup.path);
  config["backend_devices"] = nlohmann::json::array();
  for (int d = 0; d < executor.devices(); ++d)
    config["backend_devices"].push_back(executor.device_name(d));
  config["ranks"] = executor.ranks();
  config["load_ms"] = setup.load_ms;
  nlohmann::json j = stats_json(config, setup.mesh, stats);
  j["mesh"]["culling"] = cull_json(setup.cull, setup.mesh);
  write_json(o.stats, j);
}

// ", 34% of the tets walked" when culling dropped any.
std::string cull_summary(const CullReport& c, const TetMesh& whole) {
  if (!c.enabled || c.visible_tets == int64_t(whole.tets.size())) return "";
  char text[64];
  std::snprintf(
      text, sizeof text, ", %.0f%% of the tets walked",
      whole.tets.empty() ? 0.0 : 100.0 * double(c.visible_tets) / double(whole.tets.size()));
  return text;
}

// "rendered 12 frame(s) 512x512 with opencl (2 devices, 2 rank(s)): ..."
void log_summary(const RenderOptions& o, const Setup& setup, FrameExecutor& executor,
                 const std::vector<FrameStats>& stats) {
  int64_t lost = 0, steps = 0;
  double render_ms = 0;
  for (const auto& s : stats) lost += s.lost_rays, steps += s.steps, render_ms += s.times.render;
  log_info("rendered " + std::to_string(o.frames) + " frame(s) " + std::to_string(o.width) + "x" +
           std::to_string(o.height) + " with " + path_summary(setup.path) + " (" +
           std::to_string(executor.devices()) + " devices, " + std::to_string(executor.ranks()) +
           " rank(s)), integrator " + integrator_label(o.integrator) +
           (o.accuracy_choice.empty() ? "" : " (" + o.accuracy_choice + ")") +
           cull_summary(setup.cull, setup.mesh) + ": " + std::to_string(steps) + " steps, " +
           std::to_string(render_ms > 0 ? double(steps) / render_ms / 1e3 : 0.0) +
           " Msteps/s, lost_rays " + std::to_string(lost));
}

// After setup.mesh changed (a time series' next file): a new context when
// its geometry is new (`built`), the walked tets again either way (the
// culling tests the scalars); setup.ctx.mesh and setup.base what frames walk.
void remake_context(const RenderOptions& o, Setup& setup, bool built) {
  if (built) {
    setup.ctx = make_frame_context(setup.mesh, setup.tf, frame_settings(o));
    setup.base = setup.ctx.mesh;
  }
  if (o.cull) {
    setup.ctx.mesh = cull_invisible(setup.mesh, setup.ctx, setup.walked, setup.cull);
    setup.base = setup.ctx.mesh;
  }
  if (built) check_frame_memory(o, setup);
}

// Frame f's mesh of a time series (frame 0's is loaded with the setup): a
// new context when its geometry is new; what stats.json says of it.
nlohmann::json next_series_mesh(const RenderOptions& o, Setup& setup, SeriesSource& series, int f) {
  const auto t0 = Clock::now();
  bool built = false;
  if (f > 0) {
    built = series.load(size_t(f), setup.mesh);
    remake_context(o, setup, built);
  }
  const SeriesFile& file = series.file(size_t(f));
  return {{"file", file.path},
          {"time", file.time},
          {"mesh", f == 0 || built ? "built" : "scalars only"},
          {"load_ms", f > 0 ? ms_since(t0) : setup.load_ms}};
}

// The master's frame loop (the only loop of a single-process run).  With a
// time series, frame f's mesh is its file's, loaded before its camera.  A
// watchdog, when given, ends the run when a frame's render does not return.
int frame_loop(const RenderOptions& o, Setup& setup, FrameExecutor& executor,
               SeriesSource* series = nullptr, Watchdog* watchdog = nullptr) {
  FramePlanner planner(planner_options(o));
  std::vector<FrameStats> stats;
  FrameBuffers buffers;
  std::vector<float> entry_depth, last_depth;
  const bool warp = planner_options(o).warps(executor.devices());
  // Relative device speeds for the LPT: none (equal), the given ones, or
  // from each frame's measured throughput of all devices of all ranks.
  std::vector<double> weights;
  if (o.device_weights == DeviceWeighting::Given) {
    if (o.given_weights.size() != size_t(executor.devices()))
      throw InputError("--device-weights: " + std::to_string(o.given_weights.size()) +
                       " speeds for " + std::to_string(executor.devices()) + " devices");
    weights = o.given_weights;
  }
  ProgressBar progress(o.frames, !o.quiet);
  if (!o.stats.empty()) make_parent(o.stats);
  // Frame f is written while frame f+1 is planned, sent and rendered; one
  // frame renders while a single frame's image waits (a run of one frame
  // writes it at once).
  FrameWriter writer(o.frames > 1 ? 1 : 0);

  // Frame f's context, view and near-plane cut: with --pipeline frame f+1
  // is planned while frame f renders, so the two alternate between two of
  // each; otherwise both are setup's.
  const bool pipeline = o.pipeline;
  FrameContext second_ctx;
  TetMesh second_clipped;
  if (pipeline) second_ctx = setup.ctx;
  FrameContext* contexts[2] = {&setup.ctx, pipeline ? &second_ctx : &setup.ctx};
  TetMesh* clipped[2] = {&setup.clipped, pipeline ? &second_clipped : &setup.clipped};
  ViewCamera views[2];
  const FramePlan* plans[2] = {nullptr, nullptr};
  const auto plan_frame = [&](int f) {
    FrameContext& c = *contexts[f % 2];
    c.camera = frame_camera(o, setup, f, &views[f % 2]);
    c.mesh = frame_mesh(*setup.base, c.camera, *clipped[f % 2]);
    // The pixels the motion brings into view, for the warp (estimate_warp.h).
    const auto newly_seen = [mesh = c.mesh](const Camera& last, const Camera& now,
                                            std::vector<uint8_t>& out, std::vector<float>& path) {
      visible_pixels(*mesh, last, now, out, &path);
    };
    const FramePlan& plan =
        planner.plan(o.width, o.height, executor.devices(), weights, &c.camera, newly_seen);
    c.quadtree = plan.decomposition ? &plan.quadtree : nullptr;
    plans[f % 2] = &plan;
  };

  for (int f = 0; f < o.frames; ++f) {
    const auto t_frame = Clock::now();
    nlohmann::json series_stats;
    if (series) series_stats = next_series_mesh(o, setup, *series, f);
    if (series && f > 0 && setup.share_series_meshes) executor.share_mesh(encode_mesh(setup.mesh));
    // --pipeline: frame f+1 planned while frame f renders, from frame f-1's
    // costs, from frame 1 on (frame 1 from frame 0's: the first frame has
    // no estimate and would leave the second unbalanced too)
    if (!pipeline || f <= 1) plan_frame(f);
    FrameContext& ctx = *contexts[f % 2];
    const FramePlan& plan = *plans[f % 2];
    PlanAhead ahead;
    if (pipeline && f >= 1 && f + 1 < o.frames)
      ahead = [&, f]() -> std::optional<AheadFrame> {
        plan_frame(f + 1);
        return AheadFrame{contexts[(f + 1) % 2], f + 1, plans[(f + 1) % 2]};
      };

    buffers.resize(o.width, o.height);
    FrameCounters counters;
    ExchangeTimes exchange;
    if (watchdog) watchdog->arm("frame " + std::to_string(f) + ": the render");
    executor.render(ctx, f, plan, buffers, counters, exchange, ahead);
    if (watchdog) watchdog->disarm();
    check_lost_rays(o, f, counters.lost_rays);

    const auto t_observe = Clock::now();
    const FrameObservation seen = planner.observe(
        measured(buffers, ctx, warp, entry_depth, last_depth), ctx.camera.pixels_per_unit());
    if (o.device_weights == DeviceWeighting::Measured)
      weights = measured_weights(plan, seen, counters);
    FrameStats fs = collect_frame_stats(o, f, ctx.camera, plan, seen, counters, exchange);
    if (o.camera.any()) fs.extra["camera"] = camera_json(views[f % 2]);
    fs.extra["observe_ms"] = ms_since(t_observe);
    if (pipeline) fs.extra["plan_ahead_ms"] = exchange.plan_ahead;
    fs.times.total = ms_since(t_frame);
    if (series) fs.extra["series"] = series_stats;

    if (!o.out.empty() && o.frames == 1)
      writer.submit(f, [&] { write_frame(o, f, buffers.image); });
    else if (!o.out.empty())  // a copy: the buffers take the next frame
      writer.submit(f, [&o, f, image = buffers.image] { write_frame(o, f, image); });
    stats.push_back(std::move(fs));
    progress.update(f + 1, std::to_string(int(stats.back().times.total)) + " ms/frame");
  }
  writer.finish();
  if (!o.out.empty())
    for (auto& s : stats) s.extra["write_ms"] = writer.write_ms()[size_t(s.index)];
  progress.finish();
  write_stats(o, setup, executor, stats);
  log_summary(o, setup, executor, stats);
  return 0;
}

// The files of --mesh run.pvd or 'run_%04d.vtu', a frame each (o.frames
// becomes their number), and the series' range.
void open_series(RenderOptions& o, std::optional<SeriesSource>& series) {
  series.emplace(o);
  if (o.frames != 1 && size_t(o.frames) != series->size())
    throw InputError("--frames " + std::to_string(o.frames) + ": " + o.mesh_path + " has " +
                     std::to_string(series->size()) + " files, one frame each");
  o.frames = int(series->size());
}

int run_local(RenderOptions& o) {
  Setup setup;
  const auto t0 = Clock::now();
  std::optional<SeriesSource> series;  // --mesh run.pvd or 'run_%04d.vtu': a frame per file
  if (!o.mesh_path.empty() && is_mesh_series(o.mesh_path)) {
    open_series(o, series);
    series->load(0, setup.mesh);
  } else {
    setup.mesh = load_mesh(o);
  }
  prepare(o, setup);
  check_frame_memory(o, setup);
  setup.load_ms = ms_since(t0);
  o.devices = setup.backend->device_count();
  LocalExecutor executor(*setup.backend);
  // One process has no receive timeouts: a device whose queue hangs would
  // hang the run.  OpenCL is watched always, other backends when asked.
  std::optional<Watchdog> watchdog;
  if (o.timeout_given || setup.backend->name() == "opencl") watchdog.emplace(o.timeout);
  return frame_loop(o, setup, executor, series ? &*series : nullptr,
                    watchdog ? &*watchdog : nullptr);
}

#ifdef PRAY_WITH_MPI
SpanCodecOptions codec_for(const RenderOptions& o, bool warp) {
  SpanCodecOptions c;
  const std::string ext = std::filesystem::path(o.out).extension().string();
  // the payload holds what the file will: 8 bits composited, half, or float
  if (ext == ".png" || ext == ".ppm")
    c.format = PixelFormat::Rgb8;
  else if (ext == ".exr" && o.half)
    c.format = PixelFormat::Half;
  c.background = o.background;
  c.path_cost = o.cost == CostMeasure::Path;
  c.warp = warp;  // the warp needs every pixel's path and entry depth (frame_loop)
  return c;
}

// Whether every file of a time series can be read here (a listing that
// fails counts as unreadable: the master then says why).
bool series_readable(const std::string& path) {
  try {
    for (const SeriesFile& f : list_mesh_series(path))
      if (::access(f.path.c_str(), R_OK) != 0) return false;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

// What the master tells the other ranks of a series it opened: the frame
// count and the range every frame's mesh is built with.
std::vector<uint8_t> series_shape(const SeriesSource& series) {
  std::vector<uint8_t> bytes;
  wire::Writer w(bytes);
  const BuildOptions& b = series.build_options();
  w.u64(series.size());
  w.u8(b.has_range ? 1 : 0);
  w.f64(b.range_lo);
  w.f64(b.range_hi);
  return bytes;
}

void take_series_shape(const std::vector<uint8_t>& bytes, RenderOptions& o) {
  wire::Reader r(bytes.data(), bytes.size(), "series shape");
  o.frames = int(r.u64());
  o.has_range = r.u8() != 0;
  o.range_lo = r.f64();
  o.range_hi = r.f64();
}

// Cluster mode: every rank loads the mesh itself when the file is readable
// everywhere, else rank 0 loads it and broadcasts it (docs/cluster.md).
// Start-up errors are agreed on collectively, so that rank 0 prints one line
// naming the failing rank and every rank exits with its code.
int run_cluster(RenderOptions& o) {
  mpi::Session session;
  const bool master = session.rank() == 0;
  if (!master) set_log_quiet(true);
  Setup setup;
  std::string message;
  int code = 0;
  auto step = [&](auto&& fn) {
    std::string error;
    int error_code = 0;
    try {
      fn();
    } catch (const std::exception& e) {
      error = e.what();
      error_code = exit_code_of(e);
    }
    if (session.agree(error.empty(), error, error_code, message, code)) return true;
    if (master) log_error(message);
    return false;
  };
  const auto t0 = Clock::now();
  const bool is_series = !o.mesh_path.empty() && is_mesh_series(o.mesh_path);
  const bool readable = is_series ? series_readable(o.mesh_path)
                                  : o.mesh_path.empty() || ::access(o.mesh_path.c_str(), R_OK) == 0;
  const bool everywhere = session.all_true(readable);
  const bool series_everywhere = session.all_true(is_series);
  const bool series_nowhere = session.all_true(!is_series);
  if (!step([&] {
        if (!series_everywhere && !series_nowhere)
          throw InputError(o.mesh_path + ": a time series on some ranks, one mesh on others");
      }))
    return code;
  std::optional<SeriesSource> series;
  if (is_series) {
    // The master lists the files and fixes the range (reading each once);
    // ranks that read the files themselves take its count and range, the
    // others are sent each frame's mesh (setup.share_series_meshes).
    std::vector<uint8_t> shape;
    if (!step([&] {
          if (!master) return;
          open_series(o, series);
          shape = series_shape(*series);
        }))
      return code;
    session.broadcast(shape);
    if (!step([&] {
          if (master) return;
          take_series_shape(shape, o);
          if (everywhere) series.emplace(o);
        }))
      return code;
    setup.share_series_meshes = !everywhere;
  }
  // A .pvtu readable everywhere: each rank reads its share of the piece
  // files, every rank assembles the mesh from all the shares.
  const bool shared_pieces = everywhere && !series && session.size() > 1 &&
                             std::filesystem::path(o.mesh_path).extension() == ".pvtu";
  if (shared_pieces) {
    std::vector<uint8_t> share;
    if (!step([&] {
          share = read_pvtu_share(o.mesh_path, field_request(o), session.rank(), session.size());
        }))
      return code;
    std::vector<std::vector<uint8_t>> shares = session.allgather_bytes(share);
    std::vector<uint8_t>().swap(share);
    if (!step([&] {
          setup.mesh = build_loaded(o, assemble_pvtu_shares(o.mesh_path, shares, field_request(o)));
        }))
      return code;
  }
  std::vector<uint8_t> bytes;
  if (!shared_pieces && !step([&] {
        if (everywhere || master) {
          if (series)
            series->load(0, setup.mesh);
          else
            setup.mesh = load_mesh(o);
        }
        if (!everywhere && master) bytes = encode_mesh(setup.mesh);
      }))
    return code;
  if (!everywhere) {
    session.broadcast(bytes);
    if (!step([&] {
          if (!master) setup.mesh = decode_mesh(bytes.data(), bytes.size());
        }))
      return code;
  }
  if (!step([&] {
        prepare(o, setup);
        check_frame_memory(o, setup);
      }))
    return code;
  setup.load_ms = ms_since(t0);

  const std::vector<int> per_rank = session.allgather(setup.backend->device_count());
  std::string names;
  for (int d = 0; d < setup.backend->device_count(); ++d)
    names += "rank " + std::to_string(session.rank()) + ": " + setup.backend->device_name(d) + "\n";
  const auto gathered = session.gather_to_master(names);
  mpi::ClusterOptions co;
  int all_devices = 0;
  for (const int d : per_rank) all_devices += d;
  co.codec = codec_for(o, planner_options(o).warps(all_devices));
  co.timeout_s = o.timeout;
  co.width = o.width;
  co.height = o.height;
  try {
    if (!master) {
      // Frame f's context before its camera (serve() clips per frame as the
      // master does): a time series' file, read here or sent.
      const auto frames = [&](int f, const std::vector<uint8_t>* mesh) -> const FrameContext& {
        if (mesh) {
          setup.mesh = decode_mesh(mesh->data(), mesh->size());
          remake_context(o, setup, /*built=*/true);
        } else if (series) {
          next_series_mesh(o, setup, *series, f);
        }
        setup.ctx.mesh = setup.base;
        return setup.ctx;
      };
      mpi::serve(session, *setup.backend, frames, co);
      return 0;
    }
    std::vector<std::string> device_names;
    for (const auto& block : gathered) {
      std::istringstream lines(block);
      for (std::string line; std::getline(lines, line);) device_names.push_back(line);
    }
    auto executor = mpi::make_master_executor(session, *setup.backend, co, per_rank, device_names);
    o.devices = setup.backend->device_count();
    const int rc = frame_loop(o, setup, *executor, series ? &*series : nullptr);
    executor->finish();
    return rc;
  } catch (const std::exception& e) {
    // A failure in the middle of a frame: stop every rank now, with one line.
    log_error(e.what());
    session.abort(exit_code_of(e));
  }
}
#endif

}  // namespace

int run_render(RenderOptions o) {
  validate(o);
  check_outputs(o);
  set_log_quiet(o.quiet);
  {  // the frame alone, before any loading
    RenderShape shape;
    shape.width = o.width;
    shape.height = o.height;
    shape.devices = std::max(1, o.devices);
    shape.double_precision = o.precision == Precision::Double;
    check_render_memory(shape, o.scene.empty() ? o.mesh_path : o.scene, available_memory());
  }
#ifdef PRAY_WITH_MPI
  if (mpi::launched_under_mpi()) return run_cluster(o);
#endif
  return run_local(o);
}

}  // namespace pray
