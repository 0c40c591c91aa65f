#include "app/render_options.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include "mesh/series.h"
#include "util/error.h"
#include "util/text_reader.h"
#include "view/camera_file.h"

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
  static const struct {
    const char* name;
    float r, g, b;
  } kNamed[] = {{"black", 0, 0, 0},
                {"white", 1, 1, 1},
                {"grey", 0.5f, 0.5f, 0.5f},
                {"gray", 0.5f, 0.5f, 0.5f},
                {"red", 1, 0, 0},
                {"green", 0, 1, 0},
                {"blue", 0, 0, 1},
                {"cyan", 0, 1, 1},
                {"magenta", 1, 0, 1},
                {"yellow", 1, 1, 0},
                {"paraview", 0.32f, 0.34f, 0.43f}};
  std::string lower;
  for (const char c : text) lower += char(std::tolower(static_cast<unsigned char>(c)));
  for (const auto& n : kNamed)
    if (lower == n.name) return {n.r, n.g, n.b};
  if (!lower.empty() && lower[0] == '#') {
    const std::string hex = lower.substr(1);
    const bool ok = (hex.size() == 6 || hex.size() == 3) &&
                    hex.find_first_not_of("0123456789abcdef") == std::string::npos;
    if (!ok) throw InputError("--background: '" + text + "' is not #rrggbb or #rgb");
    const size_t digits = hex.size() / 3;
    std::array<float, 3> c{};
    for (size_t k = 0; k < 3; ++k) {
      const int v = std::stoi(hex.substr(k * digits, digits), nullptr, 16);
      c[k] = float(digits == 1 ? v * 17 : v) / 255.0f;
    }
    return c;
  }
  if (text.find(',') == std::string::npos)
    throw InputError("--background: '" + text +
                     "' is not a colour (black, white, grey, red, green, blue, cyan, magenta, "
                     "yellow, paraview, #rrggbb or R,G,B)");
  const auto v = parse_numbers("--background", text, 3);
  for (double c : v)
    if (c < 0 || c > 1) throw InputError("--background: components must lie in [0, 1]");
  return {float(v[0]), float(v[1]), float(v[2])};
}

void parse_size(const std::string& size, bool width_given, bool height_given, RenderOptions& o) {
  if (!size.empty()) {
    if (width_given || height_given)
      throw InputError("--size and --width/--height: give one (--size N or WxH)");
    const size_t x = size.find_first_of("xX");
    const auto side = [&](const std::string& t) {
      int v = 0;
      try {
        size_t used = 0;
        v = std::stoi(t, &used);
        if (used != t.size() || t.empty() || !std::isdigit(static_cast<unsigned char>(t[0])))
          throw std::invalid_argument(t);
      } catch (const std::exception&) {
        throw InputError("--size: '" + size + "' is not N or WxH");
      }
      return v;
    };
    o.width = side(size.substr(0, x));
    o.height = x == std::string::npos ? o.width : side(size.substr(x + 1));
    return;
  }
  if (width_given && !height_given) o.height = o.width;
  if (height_given && !width_given) o.width = o.height;
}

const ChoiceTable<BackendChoice, 4> kBackendChoices{
    "--backend",
    {{"auto", BackendChoice::Auto, "the fastest here, raced once and cached"},
     {"opencl", BackendChoice::OpenCl, "the kernels on every OpenCL device"},
     {"cpu", BackendChoice::Cpu, "the same maths as the kernels, on threads"},
     {"reference", BackendChoice::Reference, "double precision ground truth"}}};

const ChoiceTable<KernelVariant, 3> kVariantChoices{
    "--variant",
    {{"auto", KernelVariant::Auto, "raced with --backend auto, else lanes"},
     {"lanes", KernelVariant::Lanes, "rays in a work-item's vector lanes"},
     {"ray", KernelVariant::Ray, "one ray a work-item"}}};

const ChoiceTable<bool, 2> kCullChoices{
    "--cull",
    {{"on", true, "walk only the tets the transfer function can see"},
     {"off", false, "walk every tet a ray crosses"}}};

const ChoiceTable<bool, 2> kEstimateChoices{
    "--estimate",
    {{"warp", true, "the last frame's costs moved with the camera"},
     {"last", false, "the last frame's costs where they were"}}};

const ChoiceTable<Precision, 2> kPrecisionChoices{
    "--precision",
    {{"float", Precision::Float, "32-bit traversal and integration"},
     {"double", Precision::Double, "64-bit"}}};

const ChoiceTable<Assignment, 2> kAssignChoices{
    "--assign",
    {{"makespan", Assignment::Makespan, "LPT over all devices, section 4.1.2"},
     {"random", Assignment::Random, "shuffled round robin, the baseline"}}};

const ChoiceTable<ProjectionScheme, 3> kProjectionChoices{
    "--projection",
    {{"quadtree", ProjectionScheme::Quadtree, "faces per quadtree node"},
     {"tiles", ProjectionScheme::Tiles, "faces per tile"},
     {"all", ProjectionScheme::All, "every face over the whole screen once"}}};

const ChoiceTable<CostMeasure, 2> kCostChoices{
    "--cost",
    {{"steps", CostMeasure::Steps, "tetrahedron steps of each pixel's ray"},
     {"path", CostMeasure::Path, "length of each pixel's ray inside the mesh"}}};

const ChoiceTable<DeviceWeighting, 3> kDeviceWeightChoices{
    "--device-weights",
    {{"equal", DeviceWeighting::Equal, "every device as fast"},
     {"measured", DeviceWeighting::Measured, "each device's throughput in the last frame"},
     {"W1,W2,...", DeviceWeighting::Given, "the devices' relative speeds, one a device"}}};

const ChoiceTable<int, 2> kTraversalChoices{
    "--traversal",
    {{"watertight", PRAY_TRAVERSAL_WATERTIGHT, "exit test on shared edge values"},
     {"plane", PRAY_TRAVERSAL_PLANE, "ME-Ray's plane test"}}};

const ChoiceTable<int, 5> kIntegratorChoices{
    "--integrator",
    {{"constant", PRAY_INTEGRATOR_CONSTANT, "midpoint scalar per segment"},
     {"linear", PRAY_INTEGRATOR_LINEAR, "linear:K, K sub-steps per segment"},
     {"preintegrated", PRAY_INTEGRATOR_PREINTEGRATED, "preintegrated:N, an N x N table"},
     {"exact", PRAY_INTEGRATOR_EXACT, "the closed form per piece"},
     {"auto", PRAY_INTEGRATOR_AUTO, "the cheapest rule meeting --tolerance"}}};

IntegratorConfig parse_integrator(const std::string& text, double tolerance) {
  IntegratorConfig c;
  c.tolerance = tolerance;
  const auto colon = text.find(':');
  const std::string name = text.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : text.substr(colon + 1);
  const bool takes_arg = name == "linear" || name == "preintegrated";
  try {
    c.kind = kIntegratorChoices.parse(name);
  } catch (const InputError&) {
    c.kind = -1;
  }
  if (c.kind < 0 || (!takes_arg && !arg.empty()))
    throw InputError("--integrator: unknown integrator '" + text +
                     "' (constant, linear[:K], preintegrated[:N], exact, auto)");
  if (c.kind == PRAY_INTEGRATOR_LINEAR) {
    c.substeps = arg.empty() ? 4 : parse_int("--integrator", arg);
    if (c.substeps < 1 || c.substeps > 1024)
      throw InputError("--integrator: linear:K needs 1 <= K <= 1024");
  } else if (c.kind == PRAY_INTEGRATOR_PREINTEGRATED) {
    c.table_size = arg.empty() ? 256 : parse_int("--integrator", arg);
    if (c.table_size < 2 || c.table_size > 4096)
      throw InputError("--integrator: preintegrated:N needs 2 <= N <= 4096");
  }
  return c;
}

std::string integrator_label(const IntegratorConfig& c) {
  const std::string name = kIntegratorChoices.name(c.kind);
  if (c.kind == PRAY_INTEGRATOR_LINEAR) return name + ":" + std::to_string(c.substeps);
  if (c.kind == PRAY_INTEGRATOR_PREINTEGRATED) return name + ":" + std::to_string(c.table_size);
  return name;
}

int parse_tiles(const std::string& text) {
  if (text == "adaptive") return 0;
  if (text.rfind("regular:", 0) != 0)
    throw InputError("--tiles: '" + text + "' is not adaptive or regular:N");
  const int n = parse_int("--tiles", text.substr(8));
  if (n < 1 || n > 1024) throw InputError("--tiles: regular:N needs 1 <= N <= 1024");
  return n;
}

void parse_device_weights(const std::string& text, RenderOptions& o) {
  if (text.find_first_of("0123456789") == std::string::npos) {
    o.device_weights = kDeviceWeightChoices.parse(text);
    return;
  }
  const size_t n = size_t(std::count(text.begin(), text.end(), ',')) + 1;
  o.given_weights = parse_numbers("--device-weights", text, n);
  for (const double w : o.given_weights)
    if (!(w > 0)) throw InputError("--device-weights: speeds must be > 0");
  o.device_weights = DeviceWeighting::Given;
}

void parse_range(const std::string& text, RenderOptions& o) {
  const auto comma = text.find(',');
  double lo = 0, hi = 0;
  if (comma == std::string::npos || !text::parse_real(text.substr(0, comma), lo) ||
      !text::parse_real(text.substr(comma + 1), hi))
    throw InputError("--range: '" + text + "' is not LO,HI");
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi))
    throw InputError("--range: needs finite LO < HI, found '" + text + "'");
  o.has_range = true;
  o.range_lo = lo, o.range_hi = hi;
}

void parse_camera_options(const CameraOptionText& t, RenderOptions& o) {
  CameraRequest c;
  if (!t.file.empty()) {
    o.camera_file = t.file;
    c = read_camera_file(t.file);
  }
  auto vector = [](const char* option, const std::string& text) {
    const auto v = parse_numbers(option, text, 3);
    return glm::dvec3(v[0], v[1], v[2]);
  };
  auto number = [](const char* option, const std::string& text) {
    double v = 0;
    if (!text::parse_real(text, v) || !std::isfinite(v))
      throw InputError(std::string(option) + ": '" + text + "' is not a number");
    return v;
  };
  if (!t.position.empty())
    c.values.position = vector("--camera-position", t.position), c.has_position = true;
  if (!t.focal_point.empty())
    c.values.focal_point = vector("--camera-focal-point", t.focal_point), c.has_focal_point = true;
  if (!t.view_up.empty()) {
    c.values.view_up = vector("--camera-view-up", t.view_up), c.has_view_up = true;
    if (c.values.view_up == glm::dvec3(0.0))
      throw InputError("--camera-view-up: the view up vector is zero");
  }
  if (!t.view_angle.empty() && !t.parallel_scale.empty())
    throw InputError(
        "--camera-view-angle and --camera-parallel-scale: give one (perspective or parallel)");
  if (!t.view_angle.empty()) {
    c.values.view_angle = number("--camera-view-angle", t.view_angle);
    if (!(c.values.view_angle > 0 && c.values.view_angle < 180))
      throw InputError("--camera-view-angle: must lie in (0, 180) degrees");
    c.has_view_angle = c.has_parallel = true;
    c.values.parallel = false;
  }
  if (!t.parallel_scale.empty()) {
    c.values.parallel_scale = number("--camera-parallel-scale", t.parallel_scale);
    if (!(c.values.parallel_scale > 0)) throw InputError("--camera-parallel-scale: must be > 0");
    c.has_parallel_scale = c.has_parallel = true;
    c.values.parallel = true;
  }
  o.camera = c;
}

nlohmann::json camera_json(const ViewCamera& c) {
  auto v = [](const glm::dvec3& p) { return nlohmann::json{p.x, p.y, p.z}; };
  return {{"projection", c.parallel ? "parallel" : "perspective"},
          {"position", v(c.position)},
          {"focal_point", v(c.focal_point)},
          {"view_up", v(c.view_up)},
          {"view_angle", c.view_angle},
          {"parallel_scale", c.parallel_scale}};
}

std::string tiles_label(int regular_tiles) {
  return regular_tiles > 0 ? "regular:" + std::to_string(regular_tiles) : "adaptive";
}

void validate(RenderOptions& o) {
  if (o.mesh_path.empty() == o.scene.empty())
    throw InputError("render: give exactly one of --mesh PATH or --scene NAME[:RES]");
  validate_rendering(o);
}

void validate_rendering(RenderOptions& o) {
  if (o.width < 1 || o.height < 1 || o.width > 16384 || o.height > 16384)
    throw InputError("--size/--width/--height: image sides must lie in [1, 16384]");
  if (o.frames < 1 || o.frames > 100000) throw InputError("--frames: must lie in [1, 100000]");
  if (!std::isfinite(o.stride)) throw InputError("--stride: not a number");
  // a float extinction times the density must stay finite
  if (!(o.density >= 0 && o.density <= 1e6)) throw InputError("--density: must lie in [0, 1e6]");
  if (!(o.opacity_unit_distance >= 0) || !std::isfinite(o.opacity_unit_distance))
    throw InputError("--opacity-unit-distance: must be a length > 0");
  if (o.devices < 0 || o.devices > 256) throw InputError("--devices: must lie in [1, 256]");
  if (o.variant != KernelVariant::Auto && o.backend != BackendChoice::Auto &&
      o.backend != BackendChoice::OpenCl)
    throw InputError(std::string("--variant ") + kVariantChoices.name(o.variant) +
                     ": a variant of the opencl backend, not of " +
                     kBackendChoices.name(o.backend));
  if (o.regular_tiles < 0 || o.regular_tiles > 1024)
    throw InputError("--tiles: regular:N needs 1 <= N <= 1024");
  if (!(o.p > 1) || !std::isfinite(o.p)) throw InputError("--p: must be > 1");
  if (o.virtual_devices < 0 || o.virtual_devices > 1 << 20)
    throw InputError("--virtual-devices: must lie in [0, 1048576]");
  if (!(o.integrator.tolerance > 0)) throw InputError("--tolerance: must be > 0");
  if (o.step_cap < 0) throw InputError("--step-cap: must be >= 0");
  if (!(o.timeout > 0)) throw InputError("--timeout: must be > 0 seconds");
  if (!(o.cutoff >= 0 && o.cutoff < 1)) throw InputError("--cutoff: must lie in [0, 1)");
  if (o.pipeline && !o.mesh_path.empty() && is_mesh_series(o.mesh_path))
    throw InputError(
        "--pipeline: not with a time series (a frame's file is read when the frame starts)");
  if (o.camera.any() && (o.rotate.rx != 0 || o.rotate.ry != 0 || o.rotate.rz != 0))
    throw InputError(
        "--rotate: turns the fitted view; with a camera (--camera, --camera-*) give its position "
        "(--stride orbits it)");
}

void hold_series_camera(RenderOptions& o, bool stride_given) {
  if (!stride_given && !o.mesh_path.empty() && is_mesh_series(o.mesh_path)) o.stride = 0;
}

void apply_tolerance(RenderOptions& o, const AccuracyGiven& given) {
  const double e = o.integrator.tolerance;
  if (!(e > 0) || !std::isfinite(e)) throw InputError("--tolerance: must be > 0");
  if (!given.cutoff) o.cutoff = std::min(e / 10, 0.5);
  const bool one_knob = !given.integrator && !given.precision;
  if (given.tolerance && one_knob)
    o.precision = e < kFloatTolerance ? Precision::Double : Precision::Float;
  if (o.integrator.kind != PRAY_INTEGRATOR_AUTO) return;
  char text[48];
  auto g = [&](double v) {
    std::snprintf(text, sizeof text, "%.3g", v);
    return std::string(text);
  };
  if (o.cutoff >= e)
    throw InputError("--cutoff " + g(o.cutoff) + ": early termination may leave that much of " +
                     "a pixel's light unseen, the whole of --tolerance " + g(e) +
                     "; give a cut-off below it");
  if (o.backend == BackendChoice::Reference) {  // its own integrator, converged, in double
    o.accuracy_choice = "the reference: double, no cut-off, far within " + g(e);
    return;
  }
  const bool dbl = o.precision == Precision::Double;
  std::string why;
  if (given.tolerance && one_knob)
    why = dbl ? ", float's rounding is not under it" : ", float's rounding is under it";
  o.accuracy_choice = "every pixel within " + g(e) + ": " + (dbl ? "double" : "float") + why +
                      "; cut-off " + g(o.cutoff) + (given.cutoff ? " (given)" : " (E/10)") +
                      ", the pieces " + g(e - o.cutoff);
}
namespace {
// The camera as asked for: the file and each field given (null: VTK's default
// or ResetCamera's fit; each frame's resolved camera is in frames[].camera).
nlohmann::json camera_config_json(const std::string& file, const CameraRequest& c) {
  using nlohmann::json;
  if (!c.any()) return nullptr;
  auto v = [](bool has, const glm::dvec3& p) { return has ? json{p.x, p.y, p.z} : json(nullptr); };
  return {{"file", file.empty() ? json(nullptr) : json(file)},
          {"position", v(c.has_position, c.values.position)},
          {"focal_point", v(c.has_focal_point, c.values.focal_point)},
          {"view_up", v(c.has_view_up, c.values.view_up)},
          {"view_angle", c.has_view_angle ? json(c.values.view_angle) : json(nullptr)},
          {"parallel_scale", c.has_parallel_scale ? json(c.values.parallel_scale) : json(nullptr)},
          {"projection", c.has_parallel ? json(c.values.parallel ? "parallel" : "perspective")
                                        : json(c.has_parallel_scale ? "parallel" : "perspective")}};
}
}  // namespace

nlohmann::json RenderOptions::config_json(const std::string& backend_used) const {
  using nlohmann::json;
  auto or_null = [](const std::string& s) { return s.empty() ? json(nullptr) : json(s); };
  return json{{"mesh", or_null(mesh_path)},
              {"scene", or_null(scene)},
              {"field", or_null(field)},
              {"cell_to_point", cell_to_point},
              {"range", has_range ? json{range_lo, range_hi} : json(nullptr)},
              {"repair", repair},
              {"width", width},
              {"height", height},
              {"rotate", {rotate.rx, rotate.ry, rotate.rz}},
              {"camera", camera_config_json(camera_file, camera)},
              {"frames", frames},
              {"stride", stride},
              {"tf", tf},
              {"density", density},
              {"opacity_unit_distance",
               opacity_unit_distance > 0 ? json(opacity_unit_distance) : json(nullptr)},
              {"background", background},
              {"backend", backend_used},
              {"variant", kVariantChoices.name(variant)},
              {"calibrate", calibrate},
              {"cull", kCullChoices.name(cull)},
              {"devices", devices},
              {"precision", kPrecisionChoices.name(precision)},
              {"tiles", tiles_label(regular_tiles)},
              {"p", p},
              {"assign", kAssignChoices.name(assign)},
              {"projection", kProjectionChoices.name(projection)},
              {"cost", kCostChoices.name(cost)},
              {"device_weights", device_weights == DeviceWeighting::Given
                                     ? json(given_weights)
                                     : json(kDeviceWeightChoices.name(device_weights))},
              {"estimate", kEstimateChoices.name(warp_estimate)},
              {"pipeline", pipeline},
              {"integrator", integrator_label(integrator)},
              {"traversal", kTraversalChoices.name(traversal)},
              {"tolerance", integrator.tolerance},
              {"virtual_devices", virtual_devices},
              {"cutoff", cutoff},
              {"step_cap", step_cap},
              {"out", or_null(out)},
              {"legend", legend},
              {"half", half},
              {"stats", or_null(stats)},
              {"stats_tiles", stats_tiles},
              {"seed", seed},
              {"timeout", timeout},
              {"strict", strict}};
}

}  // namespace pray
