// host/app/render_command.cpp — `pray render`: the options checked, one
// process's frames (renderer.h) or every MPI rank's (cluster_startup.h and
// the master's frame_loop.h), and what the command writes: each frame's
// image, stats.json and the summary line.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>

#include "app/commands.h"
#include "app/frame_loop.h"
#include "app/frame_writer.h"
#include "app/outputs.h"
#include "app/progress.h"
#include "app/render_setup.h"
#include "app/renderer.h"
#include "app/stats.h"
#include "io/image.h"
#include "render/render_memory.h"
#include "util/error.h"
#include "util/log.h"
#include "util/memory.h"

#ifdef PRAY_WITH_MPI
#include "app/cluster_startup.h"
#endif

namespace pray {
namespace {

void make_parent(const std::string& path) {
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::exists(parent)) {
    std::filesystem::create_directories(parent);
    log_info("created the folder " + parent.string() + " for " + path);
  }
}

// Writes frame f's image; its time is reported apart (write_ms), so that
// times_ms.total compares across outputs.
void write_frame(const RenderOptions& o, int f, const Image& image) {
  WriteOptions wo;
  wo.background = o.background;
  wo.half = o.half;
  write_image(frame_output(o, f), image, wo);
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
void log_summary(const RenderOptions& o, const RenderSetup& setup, const FrameExecutor& executor,
                 const std::vector<FrameStats>& stats) {
  int64_t lost = 0, steps = 0;
  double render_ms = 0;
  for (const auto& s : stats)
    lost += s.counters.lost_rays, steps += s.counters.steps, render_ms += s.counters.render_ms;
  const Camera& camera = setup.ctx.camera;
  log_info("rendered " + std::to_string(o.frames) + " frame(s) " + std::to_string(camera.width) +
           "x" + std::to_string(camera.height) + " with " + path_summary(setup.path) + " (" +
           std::to_string(executor.devices()) + " devices, " + std::to_string(executor.ranks()) +
           " rank(s)), integrator " + integrator_label(o.integrator) +
           (o.accuracy_choice.empty() ? "" : " (" + o.accuracy_choice + ")") +
           cull_summary(setup.cull, setup.mesh) + ": " + std::to_string(steps) + " steps, " +
           std::to_string(render_ms > 0 ? double(steps) / render_ms / 1e3 : 0.0) +
           " Msteps/s, lost_rays " + std::to_string(lost));
}

// The frames `run` renders (the master's, the only frames of a single
// process) into --out's files, --stats and the summary line.
using RunFrames = std::function<std::vector<FrameStats>(const FrameSink&)>;
int write_run(const RenderOptions& o, const RenderSetup& setup, const FrameExecutor& executor,
              const RunFrames& run) {
  ProgressBar progress(o.frames, !o.quiet);
  if (!o.stats.empty()) make_parent(o.stats);
  // Frame f is written while frame f+1 is planned, sent and rendered: two
  // frames are written at once and two wait (a run of one frame writes it at
  // once, from the frame's buffers).
  FrameWriter writer(o.frames > 1 ? 2 : 0, 2);
  std::vector<FrameStats> stats = run([&](Image& image, const FrameStats& fs) {
    const int f = fs.index;
    if (!o.out.empty() && o.frames == 1) {
      writer.submit(f, [&] { write_frame(o, f, image); });
    } else if (!o.out.empty()) {  // the image to the writer, the frame takes one it wrote
      Image taken = writer.spare();
      std::swap(taken, image);
      writer.submit(f, std::move(taken), [&o, f](const Image& done) { write_frame(o, f, done); });
    }
    progress.update(f + 1, std::to_string(int(fs.total_ms)) + " ms/frame");
  });
  writer.finish();
  if (!o.out.empty())
    for (auto& s : stats) s.write_ms = writer.write_ms()[size_t(s.index)];
  progress.finish();
  if (!o.stats.empty()) write_json(o.stats, run_stats_json(o, setup, executor, stats));
  log_summary(o, setup, executor, stats);
  if (o.out.empty())
    log_info(o.stats.empty() ? "no --out: rendered, but no image is written"
                             : "no --out: no image is written, only the statistics (--stats)");
  return 0;
}

int run_local(const RenderOptions& o) {
  Renderer renderer(o);
  return write_run(renderer.options(), renderer.setup(), renderer.executor(),
                   [&](const FrameSink& sink) { return renderer.render(sink); });
}

#ifdef PRAY_WITH_MPI
// Cluster mode (docs/cluster.md): the start-up on every rank, then the
// leaders serve the master's plans while the master runs the frame loop.
int run_cluster(RenderOptions& o) {
  mpi::Session session;
  const bool master = session.rank() == 0;
  if (!master) set_log_quiet(true);
  ClusterStart start;
  try {
    start_cluster(session, o, start);
  } catch (const StartupFailed& e) {
    return e.exit_code();  // rank 0 has printed the line
  }
  try {
    if (!master) {
      serve_frames(session, o, start);
      return 0;
    }
    auto executor = master_executor(session, start);
    o.devices = start.setup.backend->device_count();
    FrameLoop loop(o, start.setup, *executor, start.series ? &*start.series : nullptr);
    const int rc =
        write_run(o, start.setup, *executor, [&](const FrameSink& sink) { return loop.run(sink); });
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
