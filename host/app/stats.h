// host/app/stats.h — the stats.json of docs/cli.md and the `pray info` JSON.
// Owns: the JSON layout (nlohmann::json) and the typed records it is
// written from.  The numbers come from the modules that measure them;
// fields a run did not compute are null, never invented.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cluster/executor.h"
#include "mesh/mesh.h"
#include "plan/frame_planner.h"
#include "render/calibration.h"
#include "render/frame.h"
#include "view/camera.h"

namespace pray {

// What the planner chose for a frame (plan/frame_planner.h's FramePlan, its
// figures without the tiles themselves).
struct PlanStats {
  int tiles = 0;
  std::optional<int> quadtree_height;
  std::optional<double> critical_w;
  int critical_rounds = 0;  // rounds of the literal critical-value loop the plan stands for
  double decomposition_ms = 0, distribution_ms = 0;
  double visibility_ms = 0, warp_ms = 0;  // the decomposition's parts
  int cell_side = 0;                      // pixels a side of the estimate's cells
};
PlanStats plan_stats(const FramePlan& plan);

// --stats-tiles: a tile of the plan, where it went and what it cost.
struct TileStats {
  Tile rect;
  int device = -1;
  double estimated_cost = 0, measured_cost = 0;
};
// Every tile of `plan` with its device and its measured cost in `seen`.
std::vector<TileStats> tile_stats(const FramePlan& plan, const FrameObservation& seen);

// A time series' frame: its file, and whether its mesh was built or took
// only the file's scalars (series_source.h).
struct SeriesFrameStats {
  std::string file;
  double time = 0;
  bool built = false;
  double load_ms = 0;
};

// One frame of stats.json: the records of the modules that own the figures
// (the plan, the planner's observation, the renderers' counters, the
// executor's exchange), each as that module wrote it, and what the frame
// loop measured around them.
struct FrameStats {
  int index = 0;
  ViewAngles angles;
  int width = 0, height = 0;  // the frame's camera's
  PlanStats plan;
  FrameObservation seen;
  FrameCounters counters;  // every rank's; counters.devices[].estimated_cost the plan's
  ExchangeTimes exchange;
  bool pipelined = false;       // --pipeline: exchange.plan_ahead is reported
  bool integrator_mix = false;  // --integrator auto: the counters' pieces by rule are reported
  bool error_bounded = false;   // the backend's integrator bounds each pixel's error (auto, exact)
  std::optional<ViewCamera> camera;  // with --camera*: the frame's vtkCamera
  std::optional<SeriesFrameStats> series;
  std::optional<std::vector<TileStats>> tile_list;  // --stats-tiles
  double observe_ms = 0;
  double plan_critical_ms = 0;     // the planning the frame's devices waited for
  double total_ms = 0;             // the frame's wall time, its image's writing apart
  std::optional<double> write_ms;  // with --out: the writing of its image

  // eq. 4.10 over the devices' render times
  double load_imbalance() const;
};

// What --cull did: the sub-mesh the renderers walk and the time to build it.
struct CullReport {
  bool enabled = false;
  int64_t visible_tets = 0;    // tets the transfer function can see
  int64_t boundary_faces = 0;  // boundary faces of their sub-mesh
  double build_ms = 0;
};

nlohmann::json mesh_json(const TetMesh& mesh);
// {"enabled", "visible_tets", "visible_fraction", "boundary_faces", "build_ms"}
nlohmann::json cull_json(const CullReport& cull, const TetMesh& whole);
nlohmann::json frame_json(const FrameStats& frame);
// stats.json's account of the rendering path: which, why, and the race's rates.
nlohmann::json path_json(const PathChoice& path);
// {"version":1, "config":..., "mesh":..., "frames":[...], "summary":...}
nlohmann::json stats_json(const nlohmann::json& config, const TetMesh& mesh,
                          const std::vector<FrameStats>& frames);

// value.dump(indent) with every string and key made valid UTF-8 first
// (text::valid_utf8: a byte that is not UTF-8 becomes the text \xNN).  The
// JSON library throws on invalid UTF-8, and names and paths from files need
// not be UTF-8.
std::string json_text(const nlohmann::json& value, int indent);

// Writes JSON (indented) through util/atomic_file.h: exclusive create,
// checked writes, fsync and close, then the rename; throws one line
// "cannot write <path>: <reason>".
void write_json(const std::string& path, const nlohmann::json& value);

}  // namespace pray
