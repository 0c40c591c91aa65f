// host/app/frame_loop.h — the frames of a run, in order: camera -> plan ->
// render -> observe, on every device the executor drives (this process's,
// or every MPI rank's).
// Owns: the planner and what it is fed (device weights, the measured frame),
// the frames in flight (the one rendering and, with --pipeline, the next,
// planned while it renders: docs/cluster.md), the check of lost rays and
// each frame's FrameStats.  Not the files: the caller's FrameSink takes each
// frame's image and stats (render_command.cpp writes them, renderer.h hands
// them to a library caller).
#pragma once

#include <functional>
#include <vector>

#include "app/render_options.h"
#include "app/render_setup.h"
#include "app/stats.h"
#include "cluster/executor.h"
#include "plan/frame_planner.h"
#include "util/watchdog.h"

namespace pray {

// Frame `stats.index`'s image (premultiplied RGBA, valid during the call:
// the next frame renders into the same buffers) and its stats.  The sink
// may take the image's storage (std::swap it with an image of its own,
// which the next frame clears and renders into).
using FrameSink = std::function<void(Image& image, const FrameStats& stats)>;

// What the planner takes from the options.
PlannerOptions planner_options(const RenderOptions& o);
// Throws InputError when --device-weights does not name a speed for each of
// the `devices` devices.
void check_device_weights(const RenderOptions& o, int devices);

class FrameLoop {
 public:
  // `setup` prepared (render_setup.h) and alive while the loop runs; with a
  // time series, frame f's mesh is its file's, loaded before its camera.  A
  // watchdog, when given, ends the run when a frame's render does not
  // return.  Throws check_device_weights' InputError.
  FrameLoop(const RenderOptions& o, RenderSetup& setup, FrameExecutor& executor,
            SeriesSource* series = nullptr, Watchdog* watchdog = nullptr);

  // Renders every frame of the options, calling `sink` after each.
  std::vector<FrameStats> run(const FrameSink& sink);
  // Renders frame f alone, planned from the frame this loop rendered last,
  // then calls `sink`: for a caller that asks for frames one at a time
  // (renderer.h's render_frame); --pipeline plans ahead only within the
  // options' frames.
  FrameStats render_frame(int f, const FrameSink& sink);

 private:
  // A frame between its plan and the end of its render: what the render
  // reads (the context: camera, walked mesh, quadtree), the near-plane cut
  // the context may point into, the vtkCamera and the plan.
  struct PlannedFrame {
    int index = -1;  // the frame planned here; -1: none yet
    FrameContext ctx;
    TetMesh clipped;
    ViewCamera view;
    const FramePlan* plan = nullptr;
    bool planned_ahead = false;  // planned while the frame before rendered (--pipeline)
  };

  void plan(PlannedFrame& frame, int f);
  // Frame f planned: the one planned ahead while frame f - 1 rendered, or
  // planned now.
  PlannedFrame& planned(int f);
  // --pipeline, from frame 1 on: frame f + 1 planned while frame f renders
  // (frame 1 from frame 0's costs: the first frame has no estimate and
  // would leave the second unbalanced too).
  PlanAhead plan_ahead(int f);
  FrameStats render(int f);
  // Hands frame `fs.index`'s image to `sink`, with the legend drawn when
  // --legend asked for one.
  void emit(const FrameSink& sink, const FrameStats& fs);
  // The next plan's screen visibility (plan/frame_planner.h prepare()):
  // frame `to` seen from the frame of `from`, whose costs it warps; none
  // for a time series (its mesh changes between frames) or a near-plane
  // cut (its walked part changes).
  void prepare_view(const FrameContext& from, int to);
  // What the planner learns from the frame just rendered.
  FrameObservation observe(const PlannedFrame& frame, const FrameCounters& counters);
  FrameStats frame_stats(const PlannedFrame& frame, const FrameObservation& seen,
                         FrameCounters counters, const ExchangeTimes& exchange) const;

  const RenderOptions& o_;
  RenderSetup& setup_;
  FrameExecutor& executor_;
  SeriesSource* series_;
  Watchdog* watchdog_;
  FramePlanner planner_;
  // Relative device speeds for the LPT: none (equal), the given ones, or
  // from each frame's measured throughput of all devices of all ranks.
  std::vector<double> weights_;
  PlannedFrame frames_[2];
  PlannedFrame* rendering_ = &frames_[0];
  PlannedFrame* ahead_ = &frames_[1];  // --pipeline: the next frame, once planned
  FrameBuffers buffers_;
  CellFrame cells_;        // what each frame measured for the next one's estimate
  double ahead_late_ = 0;  // how long the last plan ahead went on past its frame's render
};

// The stats.json object of a run: the options in force, the path, the
// devices, the mesh and its culling, every frame and the summary.
nlohmann::json run_stats_json(const RenderOptions& o, const RenderSetup& setup,
                              const FrameExecutor& executor, const std::vector<FrameStats>& frames);

}  // namespace pray
