// host/app/renderer.h — pray's frames in one process, for `pray render`
// and for a caller that holds a mesh already built (a library, the Python
// module): the same setup and frame loop either way, without the files.
//
//   RenderOptions o;                      // render_options.h: what the CLI's options set
//   o.width = o.height = 512;
//   o.frames = 8;
//   o.tf = "fire";
//   Renderer renderer(build_mesh(std::move(raw)), o);   // mesh/mesh.h
//   std::vector<FrameStats> stats = renderer.render(
//       [&](Image& image, const FrameStats& frame) { /* copy or swap image.rgba */ });
//   nlohmann::json j = renderer.stats_json(stats);      // what --stats writes
//
// The CLI does three things beyond the options' values that a caller does
// itself where it wants them: apply_tolerance() (render_options.h: the one
// knob --tolerance, the cut-off E / 10), parse_camera_options() (a .pvcc
// file and the --camera-* texts into options.camera) and set_log_quiet()
// (util/log.h: warnings go to stderr unless quiet).
//
// Owns: a process's RenderSetup (render_setup.h), its LocalExecutor and
// the watchdog of a run whose renders could hang (OpenCL, or --timeout).
// A cluster run (`pray render` under mpirun) has its own start-up
// (cluster_startup.h) and the same frame loop (frame_loop.h).
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "app/frame_loop.h"
#include "app/render_options.h"
#include "app/render_setup.h"
#include "app/series_source.h"
#include "app/stats.h"
#include "cluster/executor.h"
#include "util/cancel.h"
#include "util/watchdog.h"

namespace pray {

class Renderer {
 public:
  // The caller's mesh: the options are checked (validate_rendering:
  // mesh_path and scene are not read, nor are out, stats and half: the
  // renderer writes no file), then the transfer function, the culling, the
  // camera and the backend (raced on frame 0's view) are set up.  Throws
  // InputError (exit code 2 in the CLI) for bad options or a frame that
  // cannot fit in memory.
  Renderer(TetMesh mesh, RenderOptions options);
  // The mesh the options name: --mesh (a time series too: a frame a file)
  // or --scene, loaded and built, then set up as above.
  explicit Renderer(RenderOptions options);
  // The caller's mesh, set up for no options yet: reset() sets it up.
  explicit Renderer(TetMesh mesh);
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  // Renders options().frames frames in order, each planned from the last
  // one's measured costs (frame 0 from none), calling `sink` after each with
  // its image (premultiplied RGBA, width x height x 4 floats, row 0 on top;
  // valid during the call) and its stats.  Each call starts the animation
  // afresh: the same frames, the same images.
  std::vector<FrameStats> render(const FrameSink& sink = {});

  // The setup made again for other options, the mesh kept (as the
  // constructor with a mesh and options sets it up); render_frame's frames
  // start over.  One that throws leaves the renderer holding the mesh, not
  // set up.
  void reset(RenderOptions options);
  // Frame f alone, planned from the frame render_frame rendered last (the
  // first: from none, as frame 0), with the view of set_view: for a caller
  // that asks for frames one at a time (the Python module); `sink` as
  // render()'s.
  FrameStats render_frame(int f, const FrameSink& sink = {});
  // The view of the frames render_frame renders next: `view`'s --rotate,
  // --stride and camera (resolved for the mesh as the setup resolves it);
  // the other options stay.  Throws InputError.
  void set_view(const RenderOptions& view);
  // The mesh, for a caller that changes it in place (new scalars, a time
  // series' next file); then mesh_changed says whether it was built anew,
  // and what depends on it is made again (remake_context).
  const TetMesh& mesh() const { return setup_->mesh; }
  TetMesh& mesh() { return setup_->mesh; }
  void mesh_changed(bool built);
  // Where the frames look for a stop request (util/cancel.h; null: none).
  void set_cancel(const CancelFlag* cancel);

  // The --stats file's object for frames this renderer rendered.
  nlohmann::json stats_json(const std::vector<FrameStats>& frames) const;

  // The options as the run takes them: devices is the backend's count,
  // frames a time series' file count.
  const RenderOptions& options() const { return *options_; }
  const RenderSetup& setup() const { return *setup_; }
  const FrameExecutor& executor() const { return *executor_; }

 private:
  void start();  // setup_->mesh loaded: prepare, memory check, executor, watchdog
  void check_set_up() const;

  std::unique_ptr<RenderOptions> options_;  // held apart: FrameLoop keeps a reference
  std::unique_ptr<RenderSetup> setup_;
  std::optional<SeriesSource> series_;  // --mesh run.pvd or 'run_%04d.vtu'
  std::unique_ptr<LocalExecutor> executor_;
  std::unique_ptr<Watchdog> watchdog_;
  std::unique_ptr<FrameLoop> loop_;  // render_frame's, kept between frames
  const CancelFlag* cancel_ = nullptr;
  bool rendered_ = false;
};

}  // namespace pray
