// host/app/stats.h — the stats.json of SPEC.md and the `pray info` JSON.
// Owns: the JSON layout (nlohmann::json).  The numbers come from the app;
// fields a run did not compute are null, never invented.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "mesh/mesh.h"
#include "render/frame.h"

namespace pray {

struct PhaseTimes {
  double decomposition = 0, distribution = 0, rotation = 0, projection = 0, render = 0, encode = 0,
         send = 0, merge = 0, total = 0;
  double plan_critical = 0;  // the planning the frame's devices waited for
};

struct FrameStats {
  int index = 0;
  ViewAngles angles;
  int width = 0, height = 0;
  int tiles = 0;
  std::optional<int> quadtree_height;
  std::optional<double> critical_w;
  PhaseTimes times;
  std::optional<double> load_imbalance;
  std::optional<double> virtual_load_imbalance;
  std::optional<double> tile_cost_stddev_vs_regular32;
  std::optional<double> estimate_error;
  int64_t rays = 0, steps = 0, lost_rays = 0, degenerate_rays = 0, terminated_rays = 0;
  std::optional<int64_t> message_bytes;
  int64_t raw_bytes = 0;
  std::vector<DeviceReport> devices;
  nlohmann::json extra = nlohmann::json::object();  // backend- or study-specific fields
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
