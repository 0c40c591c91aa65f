#include "app/render_cli.h"

#include "util/error.h"

namespace pray {
namespace {

// The CLI's text for an option with a choice table: what it does, then its
// choices.
template <class Table>
std::string choice_help(const char* what, const Table& table) {
  return std::string(what) + ": " + table.help();
}

}  // namespace

RenderCommandLine::RenderCommandLine(CLI::App& command) : command_(command) {
  CLI::App* render = &command;
  auto* src = render->add_option_group("source");
  src->add_option("--mesh", ro_.mesh_path, "mesh file (.off, .vtk, .vtu, .pvtu, .node/.ele)");
  src->add_option("--scene", ro_.scene, "built-in scene: cube:N, shell:N, post:N, demo");
  src->require_option(1);
  render->add_option("--field", ro_.field, "scalar field (VTK point- or cell-data array name)");
  render->add_flag("--cell-to-point", ro_.cell_to_point,
                   "cell data averaged onto the points (ParaView's Cell Data to Point Data)");
  render->add_option("--range", range_,
                     "LO,HI: the transfer function spans LO..HI (values outside clamp)");
  render->add_flag("--repair", ro_.repair,
                   "drop degenerate, non-manifold and folded cells, merge coincident vertices, "
                   "with a warning");
  render->add_option("--size", size_, "square image side N");
  render->add_option("--width", ro_.width, "image width");
  render->add_option("--height", ro_.height, "image height");
  render->add_option("--rotate", rotate_, "RX,RY,RZ in degrees, P.Rx.Ry.Rz (eq. 3.4)");
  render->add_option("--camera", camera_.file,
                     "ParaView camera file (.pvcc, \"Save Camera\"); replaces the fitted view");
  render->add_option("--camera-position", camera_.position, "X,Y,Z of the eye (vtkCamera)");
  render->add_option("--camera-focal-point", camera_.focal_point,
                     "X,Y,Z the view looks at (default: the bounds' centre)");
  render->add_option("--camera-view-up", camera_.view_up, "X,Y,Z up direction (default 0,1,0)");
  render->add_option("--camera-view-angle", camera_.view_angle,
                     "perspective: vertical full angle in degrees (default 30)");
  render->add_option("--camera-parallel-scale", camera_.parallel_scale,
                     "parallel projection: half the view's height in world units");
  render->add_option("--frames", ro_.frames, "frames of the animation path");
  render->add_option("--stride", ro_.stride,
                     "degrees added to RY per frame (with a camera: orbit about view up)");
  render->add_option("--tf", ro_.tf,
                     "transfer function preset (grey, rainbow, fire, bands) or file");
  render->add_option("--density", ro_.density, "extinction scale");
  render->add_option("--cull", cull_, choice_help("culling", kCullChoices));
  render->add_option("--background", background_, "R,G,B under 8-bit outputs");
  render->add_option("--backend", backend_, choice_help("renderer", kBackendChoices));
  render->add_option("--variant", variant_,
                     choice_help("OpenCL traversal kernel", kVariantChoices));
  render->add_flag("--calibrate", ro_.calibrate,
                   "--backend auto: race the paths again instead of taking the cached choice");
  render->add_option("--devices", ro_.devices, "rendering devices per rank");
  render->add_option("--precision", precision_, choice_help("arithmetic", kPrecisionChoices));
  render->add_option("--tiles", tiles_, "adaptive (quadtree, section 4.1.1) | regular:N (N x N)");
  render->add_option("--p", ro_.p, "critical value adjustment parameter (eq. 4.9)");
  render->add_option("--assign", assign_, choice_help("tiles to devices", kAssignChoices));
  render->add_option("--projection", projection_,
                     choice_help("boundary face projection", kProjectionChoices));
  render->add_option("--cost", cost_, choice_help("per-pixel cost estimate", kCostChoices));
  render->add_option("--estimate", estimate_, choice_help("next frame's cost", kEstimateChoices));
  render->add_flag("--pipeline", ro_.pipeline,
                   "plan frame k+1 from frame k-1's costs and send it before frame k is merged: "
                   "MPI leaders never wait for the master");
  render->add_option("--device-weights", device_weights_,
                     choice_help("device speeds of the LPT", kDeviceWeightChoices));
  render->add_option(
      "--integrator", integrator_,
      choice_help("emission-absorption rule (docs/accuracy.md)", kIntegratorChoices));
  render->add_option("--traversal", traversal_, choice_help("exit test", kTraversalChoices));
  render->add_option("--tolerance", tolerance_,
                     "bound on every pixel's RGBA error (auto); alone, it also picks precision "
                     "and cut-off");
  render->add_option("--virtual-devices", ro_.virtual_devices, "simulate P devices");
  render->add_option("--cutoff", ro_.cutoff,
                     "early ray termination at this transmittance (default: --tolerance / 10)");
  render->add_option("--step-cap", ro_.step_cap,
                     "steps per ray before it counts as lost (0: tets + 16)");
  render->add_option("--seed", ro_.seed, "seed of --assign random");
  render->add_option("--timeout", ro_.timeout,
                     "seconds to wait for a rank, or for a frame's render in one process (OpenCL, "
                     "or any backend when given), before stopping the job");
  render->add_flag("--strict", ro_.strict, "a frame with lost rays ends the run with exit code 1");
  render->add_option("--out", ro_.out, "image: .exr, .png or .ppm (%04d numbers frames)");
  render->add_flag("--half", ro_.half, "EXR output in 16-bit half channels");
  render->add_option("--stats", ro_.stats, "statistics JSON");
  render->add_flag("--quiet", ro_.quiet, "no progress or summary");
  render->add_flag("--stats-tiles", ro_.stats_tiles,
                   "list every tile (rect, device, estimated and measured cost) in --stats");
}

RenderOptions RenderCommandLine::options() const {
  RenderOptions ro = ro_;
  if (!size_.empty()) {
    try {
      size_t used = 0;
      ro.width = ro.height = std::stoi(size_, &used);
      if (used != size_.size()) throw std::invalid_argument(size_);
    } catch (const std::exception&) {
      throw InputError("--size: '" + size_ + "' is not an integer");
    }
  }
  if (!range_.empty()) parse_range(range_, ro);
  ro.rotate = parse_angles(rotate_);
  parse_camera_options(camera_, ro);
  ro.background = parse_colour(background_);
  ro.backend = kBackendChoices.parse(backend_);
  ro.variant = kVariantChoices.parse(variant_);
  ro.cull = kCullChoices.parse(cull_);
  ro.precision = kPrecisionChoices.parse(precision_);
  ro.regular_tiles = parse_tiles(tiles_);
  ro.assign = kAssignChoices.parse(assign_);
  ro.projection = kProjectionChoices.parse(projection_);
  ro.cost = kCostChoices.parse(cost_);
  ro.warp_estimate = kEstimateChoices.parse(estimate_);
  parse_device_weights(device_weights_, ro);
  ro.integrator = parse_integrator(integrator_, tolerance_);
  AccuracyGiven given;
  given.tolerance = command_.count("--tolerance") > 0;
  given.integrator = command_.count("--integrator") > 0;
  given.precision = command_.count("--precision") > 0;
  given.cutoff = command_.count("--cutoff") > 0;
  apply_tolerance(ro, given);
  ro.traversal = kTraversalChoices.parse(traversal_);
  ro.timeout_given = command_.count("--timeout") > 0;
  return ro;
}

RenderOptions parse_render_arguments(const std::vector<std::string>& args) {
  CLI::App render{"pray render"};
  RenderCommandLine line(render);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 parses from the back
  try {
    render.parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw InputError(e.what());
  }
  return line.options();
}

std::vector<std::string> render_option_names() {
  CLI::App render{"pray render"};
  RenderCommandLine line(render);
  std::vector<std::string> names;
  for (const CLI::Option* o : render.get_options())
    for (const std::string& n : o->get_lnames()) names.push_back("--" + n);
  for (const CLI::App* group : render.get_subcommands({}))
    for (const CLI::Option* o : group->get_options())
      for (const std::string& n : o->get_lnames()) names.push_back("--" + n);
  return names;
}

}  // namespace pray
