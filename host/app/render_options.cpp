#include "app/render_options.h"

#include <cmath>
#include <sstream>
#include <vector>

#include "mesh/mesh.h"

namespace pray {
namespace {

std::vector<double> parse_numbers(const std::string& option, const std::string& text,
                                  size_t count) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v))
      throw InputError(option + ": '" + text + "' is not " + std::to_string(count) +
                       " comma-separated numbers");
    out.push_back(v);
  }
  if (out.size() != count)
    throw InputError(option + ": '" + text + "' is not " + std::to_string(count) +
                     " comma-separated numbers");
  return out;
}

int parse_int(const std::string& option, const std::string& text) {
  size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size())
    throw InputError(option + ": '" + text + "' is not an integer");
  return v;
}

}  // namespace

ViewAngles parse_angles(const std::string& text) {
  const auto v = parse_numbers("--rotate", text, 3);
  return {v[0], v[1], v[2]};
}

std::array<float, 3> parse_colour(const std::string& text) {
  const auto v = parse_numbers("--background", text, 3);
  for (double c : v)
    if (c < 0 || c > 1) throw InputError("--background: components must lie in [0, 1]");
  return {float(v[0]), float(v[1]), float(v[2])};
}

IntegratorConfig parse_integrator(const std::string& text, double tolerance) {
  IntegratorConfig c;
  c.tolerance = tolerance;
  const auto colon = text.find(':');
  const std::string name = text.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : text.substr(colon + 1);
  if (name == "constant" && arg.empty()) {
    c.kind = PRAY_INTEGRATOR_CONSTANT;
  } else if (name == "linear") {
    c.kind = PRAY_INTEGRATOR_LINEAR;
    c.substeps = arg.empty() ? 4 : parse_int("--integrator", arg);
    if (c.substeps < 1 || c.substeps > 1024)
      throw InputError("--integrator: linear:K needs 1 <= K <= 1024");
  } else if (name == "preintegrated") {
    c.kind = PRAY_INTEGRATOR_PREINTEGRATED;
    c.table_size = arg.empty() ? 256 : parse_int("--integrator", arg);
    if (c.table_size < 2 || c.table_size > 4096)
      throw InputError("--integrator: preintegrated:N needs 2 <= N <= 4096");
  } else if (name == "exact" && arg.empty()) {
    c.kind = PRAY_INTEGRATOR_EXACT;
  } else if (name == "auto" && arg.empty()) {
    c.kind = PRAY_INTEGRATOR_AUTO;
  } else {
    throw InputError("--integrator: unknown integrator '" + text +
                     "' (constant, linear[:K], preintegrated[:N], exact, auto)");
  }
  return c;
}

Precision parse_precision(const std::string& text) {
  if (text == "float") return Precision::Float;
  if (text == "double") return Precision::Double;
  throw InputError("--precision: '" + text + "' is not float or double");
}

int parse_traversal(const std::string& text) {
  if (text == "watertight") return PRAY_TRAVERSAL_WATERTIGHT;
  if (text == "plane") return PRAY_TRAVERSAL_PLANE;
  throw InputError("--traversal: '" + text + "' is not watertight or plane");
}

const char* traversal_name(int t) { return t == PRAY_TRAVERSAL_PLANE ? "plane" : "watertight"; }

ProjectionScheme parse_projection(const std::string& text) {
  if (text == "all") return ProjectionScheme::All;
  if (text == "tiles") return ProjectionScheme::Tiles;
  if (text == "quadtree") return ProjectionScheme::Quadtree;
  throw InputError("--projection: '" + text + "' is not quadtree, tiles or all");
}

const char* projection_name(ProjectionScheme p) {
  switch (p) {
    case ProjectionScheme::All:
      return "all";
    case ProjectionScheme::Tiles:
      return "tiles";
    case ProjectionScheme::Quadtree:
      return "quadtree";
  }
  return "?";
}

const char* precision_name(Precision p) {
  return p == Precision::Double ? "double" : "float";
}

std::string integrator_label(const IntegratorConfig& c) {
  switch (c.kind) {
    case PRAY_INTEGRATOR_CONSTANT:
      return "constant";
    case PRAY_INTEGRATOR_LINEAR:
      return "linear:" + std::to_string(c.substeps);
    default:
      return "unknown";
  }
}

int RenderOptions::regular_tiles() const {
  if (tiles.rfind("regular:", 0) == 0) return parse_int("--tiles", tiles.substr(8));
  return 0;
}

void validate(RenderOptions& o) {
  if (o.mesh_path.empty() == o.scene.empty())
    throw InputError("render: give exactly one of --mesh PATH or --scene NAME[:RES]");
  if (o.width < 1 || o.height < 1 || o.width > 16384 || o.height > 16384)
    throw InputError("--size/--width/--height: image sides must lie in [1, 16384]");
  if (o.frames < 1 || o.frames > 100000) throw InputError("--frames: must lie in [1, 100000]");
  if (!std::isfinite(o.stride)) throw InputError("--stride: not a number");
  // a float extinction times the density must stay finite
  if (!(o.density >= 0 && o.density <= 1e6)) throw InputError("--density: must lie in [0, 1e6]");
  if (!o.backend.empty() && o.backend != "opencl" && o.backend != "cpu" && o.backend != "reference")
    throw InputError("--backend: '" + o.backend + "' is not opencl, cpu or reference");
  if (o.devices < 0 || o.devices > 256) throw InputError("--devices: must lie in [1, 256]");
  if (o.tiles != "adaptive") {
    if (o.tiles.rfind("regular:", 0) != 0)
      throw InputError("--tiles: '" + o.tiles + "' is not adaptive or regular:N");
    const int n = o.regular_tiles();
    if (n < 1 || n > 1024) throw InputError("--tiles: regular:N needs 1 <= N <= 1024");
  }
  if (!(o.p > 1) || !std::isfinite(o.p)) throw InputError("--p: must be > 1");
  if (o.assign != "makespan" && o.assign != "random")
    throw InputError("--assign: '" + o.assign + "' is not makespan or random");
  if (o.cost != "steps" && o.cost != "path")
    throw InputError("--cost: '" + o.cost + "' is not steps or path");
  if (o.device_weights != "equal" && o.device_weights != "measured")
    throw InputError("--device-weights: '" + o.device_weights + "' is not equal or measured");
  if (o.virtual_devices < 0 || o.virtual_devices > 1 << 20)
    throw InputError("--virtual-devices: must lie in [0, 1048576]");
  if (!(o.integrator.tolerance > 0)) throw InputError("--tolerance: must be > 0");
  if (o.step_cap < 0) throw InputError("--step-cap: must be >= 0");
  if (!(o.timeout > 0)) throw InputError("--timeout: must be > 0 seconds");
  if (!(o.cutoff >= 0 && o.cutoff < 1)) throw InputError("--cutoff: must lie in [0, 1)");
}

nlohmann::json RenderOptions::config_json() const {
  using nlohmann::json;
  auto or_null = [](const std::string& s) { return s.empty() ? json(nullptr) : json(s); };
  return json{{"mesh", or_null(mesh_path)},
              {"scene", or_null(scene)},
              {"field", or_null(field)},
              {"repair", repair},
              {"width", width},
              {"height", height},
              {"rotate", {rotate.rx, rotate.ry, rotate.rz}},
              {"frames", frames},
              {"stride", stride},
              {"tf", tf},
              {"density", density},
              {"background", background},
              {"backend", backend},
              {"devices", devices},
              {"precision", precision_name(precision)},
              {"tiles", tiles},
              {"p", p},
              {"assign", assign},
              {"projection", projection_name(projection)},
              {"cost", cost},
              {"device_weights", device_weights},
              {"integrator", integrator_label(integrator)},
              {"traversal", traversal_name(traversal)},
              {"tolerance", integrator.tolerance},
              {"virtual_devices", virtual_devices},
              {"cutoff", cutoff},
              {"step_cap", step_cap},
              {"out", or_null(out)},
              {"half", half},
              {"stats", or_null(stats)},
              {"stats_tiles", stats_tiles},
              {"seed", seed},
              {"timeout", timeout}};
}

}  // namespace pray
