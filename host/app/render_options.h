// host/app/render_options.h — every option of `pray render` (SPEC.md), parsed
// and checked.  Owns: defaults, validation with one-line errors, and the
// "config" object of stats.json (every option in force).
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>

#include "render/frame.h"
#include "view/camera.h"

namespace pray {

struct RenderOptions {
  std::string mesh_path, scene, field;
  bool repair = false;
  int width = 512, height = 512;
  ViewAngles rotate;
  int frames = 1;
  double stride = 2.0;
  std::string tf = "rainbow";
  double density = 1.0;
  std::array<float, 3> background{0, 0, 0};
  std::string backend;  // "" = opencl if available, else cpu
  int devices = 0;      // 0 = backend default
  Precision precision = Precision::Float;
  std::string tiles = "adaptive";  // adaptive | regular:N
  double p = 2.9;
  std::string assign = "makespan";  // makespan | random
  ProjectionScheme projection = ProjectionScheme::Quadtree;
  std::string cost = "steps";  // steps | path: per-pixel cost of the estimate
  std::string device_weights = "equal";  // equal | measured (throughput of the last frame)
  IntegratorConfig integrator;
  std::string integrator_name = "auto";
  int traversal = PRAY_TRAVERSAL_WATERTIGHT;
  int virtual_devices = 0;
  double cutoff = 1e-4;
  int64_t step_cap = 0;  // steps per ray before it counts as lost (0: tets + 16)
  std::string out, stats;
  bool half = false;  // EXR: 16-bit half channels (and half sub-image payloads)
  bool quiet = false;
  bool stats_tiles = false;  // include every tile (rect, device, costs) in stats.json
  uint64_t seed = 1;
  double timeout = 600;  // cluster: longest wait for a rank's message (s)

  int regular_tiles() const;  // N of regular:N, or 0 for adaptive
  nlohmann::json config_json() const;
};

// Parsers for option values; throw InputError with one line naming the option.
ViewAngles parse_angles(const std::string& text);
std::array<float, 3> parse_colour(const std::string& text);
IntegratorConfig parse_integrator(const std::string& text, double tolerance);
Precision parse_precision(const std::string& text);
ProjectionScheme parse_projection(const std::string& text);
int parse_traversal(const std::string& text);
const char* traversal_name(int traversal);
void validate(RenderOptions& options);  // also fills derived fields

const char* projection_name(ProjectionScheme p);
const char* precision_name(Precision p);
std::string integrator_label(const IntegratorConfig& c);

}  // namespace pray
