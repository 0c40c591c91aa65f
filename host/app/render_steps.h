// host/app/render_steps.h — the steps of `pray render` that a library
// caller (app/library.h) takes too: the set-up before the first frame
// (transfer function, frame context, culling, camera, backend) and a frame's
// camera, plan inputs, lost-ray check and statistics.  Defined in
// render_command.cpp, whose frame loop is their first user.
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "app/render_options.h"
#include "app/stats.h"
#include "cluster/executor.h"
#include "optics/transfer_function.h"
#include "plan/frame_planner.h"
#include "render/backend.h"
#include "render/calibration.h"
#include "render/frame.h"

namespace pray {
namespace render_steps {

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

// The scalar --field, --cell-to-point ask for; the build --repair and
// --range ask for.
FieldRequest field_request(const RenderOptions& o);
BuildOptions build_options(const RenderOptions& o);
// The mesh of a loaded file or scene (`raw`), refusing first what cannot fit
// in memory; `map`, when given, gets build_mesh's numbering.
TetMesh build_loaded(const RenderOptions& o, RawMesh raw, BuildMap* map = nullptr);
// --mesh or --scene, loaded and built.
TetMesh load_mesh(const RenderOptions& o, BuildMap* map = nullptr);

// Transfer function, frame context and backend for a loaded mesh (the
// backend raced on the first frame's view).
void prepare(const RenderOptions& o, Setup& s);
// The frame and the devices' working sets for this mesh and backend.
void check_frame_memory(const RenderOptions& o, const Setup& s);
// After setup.mesh changed: a new context when its geometry is new
// (`built`), the walked tets again either way.
void remake_context(const RenderOptions& o, Setup& setup, bool built);
// Frame f's camera: the fit at --rotate plus f strides about y (eq. 3.4), or
// the explicit camera orbited f strides about its view up.  `view`, when
// given, gets the latter's vtkCamera.
Camera frame_camera(const RenderOptions& o, const Setup& s, int f, ViewCamera* view = nullptr);
PlannerOptions planner_options(const RenderOptions& o);
// Each device's throughput in a frame, for --device-weights measured.
std::vector<double> measured_weights(const FramePlan& plan, const FrameObservation& seen,
                                     const FrameCounters& counters);
// What the planner learns from a frame (the depths only when it warps).
MeasuredFrame measured(const FrameBuffers& b, const FrameContext& ctx, bool warp,
                       std::vector<float>& depth, std::vector<float>& last_depth);
// A warning for lost rays, or with --strict the error that ends the run.
void check_lost_rays(const RenderOptions& o, int f, int64_t lost);
// stats.json's record of frame f.
FrameStats collect_frame_stats(const RenderOptions& o, int f, const Camera& camera,
                               const FramePlan& plan, const FrameObservation& seen,
                               FrameCounters counters, const ExchangeTimes& exchange);
// stats.json of the frames rendered.
nlohmann::json stats_document(const RenderOptions& o, const Setup& setup, FrameExecutor& executor,
                              const std::vector<FrameStats>& stats);
// stats.json's account of the path, and the summary line's.
nlohmann::json path_json(const PathChoice& p);
std::string path_summary(const PathChoice& p);

}  // namespace render_steps
}  // namespace pray
