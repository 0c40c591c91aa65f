#include "app/render_cli.h"

#include <functional>

#include "optics/transfer_function.h"
#include "util/error.h"

namespace pray {
namespace {

// An option whose value is one of `table`'s names, parsed into `value`; its
// help: what it does, then its choices; its default: the name of `value`.
template <class Value, size_t N>
CLI::Option* add_choice(CLI::App* command, Value& value, const ChoiceTable<Value, N>& table,
                        const char* what) {
  return command
      ->add_option_function<std::string>(
          table.option, [&value, &table](const std::string& text) { value = table.parse(text); },
          std::string(what) + ": " + table.help())
      ->default_str(table.name(value));
}

// An option whose text `parse` reads (a parser of render_options.h); --help
// shows `default_text` when given.
CLI::Option* add_parsed(CLI::App* command, const char* name,
                        std::function<void(const std::string&)> parse, const std::string& help,
                        const std::string& default_text = "") {
  CLI::Option* option = command->add_option_function<std::string>(name, std::move(parse), help);
  if (!default_text.empty()) option->default_str(default_text);
  return option;
}

// "grey, rainbow, fire, bands, Cool to Warm, ..." as --tf's help lists them.
std::string preset_list() {
  std::string list;
  for (const auto& name : transfer_function_presets()) list += (list.empty() ? "" : ", ") + name;
  return list;
}

void add_source_options(CLI::App* render, RenderOptions& o) {
  auto* src = render->add_option_group("source");
  src->add_option("--mesh", o.mesh_path,
                  "mesh file (.off, .vtk, .vtu, .pvtu, .node/.ele) or time series (.pvd, "
                  "'run_%04d.vtu')");
  src->add_option("--scene", o.scene,
                  "built-in scene: cube:N, shell:N, post:N, demo (scene:NAME as info spells it, "
                  "too)");
  src->require_option(1);
  render->add_option("--field", o.field,
                     "scalar field (VTK point- or cell-data array name); NAME:magnitude|x|y|z|K "
                     "for a component of a vector array (a bare vector name: its magnitude)");
  render->add_flag("--cell-to-point", o.cell_to_point,
                   "cell data averaged onto the points (ParaView's Cell Data to Point Data)");
  add_parsed(
      render, "--range", [&o](const std::string& t) { parse_range(t, o); },
      "LO,HI: the transfer function spans LO..HI (values outside clamp)");
  render->add_flag("--repair", o.repair,
                   "drop degenerate, non-manifold and folded cells, merge coincident vertices, "
                   "with a warning");
}

// The image and the views of the animation.  The camera options are read
// together after the command line (parse_camera_options: the file first,
// then each option over it).
void add_view_options(CLI::App* render, RenderOptions& o, CameraOptionText& camera) {
  auto* size = add_parsed(
      render, "--size", [&o](const std::string& t) { parse_size(t, false, false, o); },
      "image size: N (N x N) or WxH", "512");
  size->excludes(render->add_option("--width", o.width, "image width (alone: a square image)"));
  size->excludes(render->add_option("--height", o.height, "image height (alone: a square image)"));
  add_parsed(
      render, "--rotate", [&o](const std::string& t) { o.rotate = parse_angles(t); },
      "RX,RY,RZ: rotation angles in degrees about x, y and z of the fitted view, applied in that "
      "order (P Rx Ry Rz, eq. 3.4)",
      "0,0,0");
  render->add_option("--camera", camera.file,
                     "ParaView camera file (.pvcc, \"Save Camera\"); replaces the fitted view");
  render->add_option("--camera-position", camera.position, "X,Y,Z of the eye (vtkCamera)");
  render->add_option("--camera-focal-point", camera.focal_point,
                     "X,Y,Z the view looks at (default: the bounds' centre)");
  render->add_option("--camera-view-up", camera.view_up, "X,Y,Z up direction (default 0,1,0)");
  render->add_option("--camera-view-angle", camera.view_angle,
                     "perspective: vertical full angle in degrees (default 30)");
  render->add_option("--camera-parallel-scale", camera.parallel_scale,
                     "parallel projection: half the view's height in world units");
  render->add_option("--frames", o.frames, "frames of the animation path");
  render->add_option("--stride", o.stride,
                     "degrees added to RY per frame (with a camera: orbit about view up); a time "
                     "series holds the camera still unless given");
}

// The transfer function and the rendering path.
void add_path_options(CLI::App* render, RenderOptions& o) {
  render->add_option("--tf", o.tf,
                     "transfer function: a preset (" + preset_list() +
                         "; any case, spaces or dashes), a ParaView colour-map .json or a .tf "
                         "file (docs/cli.md)");
  render->add_option("--density", o.density,
                     "extinction scale: the transfer function's extinction times this");
  render->add_option("--opacity-unit-distance", o.opacity_unit_distance,
                     "world length the extinction is given per (ParaView's Scalar Opacity Unit "
                     "Distance); 0: the mesh's diagonal over the cube root of its tets");
  add_choice(render, o.cull, kCullChoices, "culling");
  add_parsed(
      render, "--background", [&o](const std::string& t) { o.background = parse_colour(t); },
      "colour under 8-bit outputs: a name (black, white, grey, paraview, ...), #rrggbb or R,G,B "
      "in [0, 1]",
      "0,0,0");
  add_choice(render, o.backend, kBackendChoices, "renderer");
  add_choice(render, o.variant, kVariantChoices, "OpenCL traversal kernel");
  render->add_flag("--calibrate", o.calibrate,
                   "--backend auto: race the paths again instead of taking the cached choice");
  render->add_option("--devices", o.devices,
                     "rendering devices per rank (0: a cpu worker per CPU this process may use, "
                     "or every OpenCL device)");
  add_choice(render, o.precision, kPrecisionChoices, "arithmetic");
}

// How a frame is cut into tiles and dealt to the devices (sections 4.1-4.2).
void add_planning_options(CLI::App* render, RenderOptions& o) {
  add_parsed(
      render, "--tiles", [&o](const std::string& t) { o.regular_tiles = parse_tiles(t); },
      "adaptive (quadtree, section 4.1.1) | regular:N (N x N)", "adaptive");
  render->add_option("--tile-split-ratio,--p", o.p,
                     "the adaptive tiles' stopping ratio: the critical tile cost stops falling "
                     "once one step multiplies the tiles' density by this (p of eq. 4.9)");
  add_choice(render, o.assign, kAssignChoices, "tiles to devices");
  add_choice(render, o.projection, kProjectionChoices, "boundary face projection");
  add_choice(render, o.cost, kCostChoices, "per-pixel cost estimate");
  add_choice(render, o.warp_estimate, kEstimateChoices, "next frame's cost");
  render->add_flag("--pipeline", o.pipeline,
                   "plan frame k+1 from frame k-1's costs and send it before frame k is merged: "
                   "MPI leaders never wait for the master");
  add_parsed(
      render, "--device-weights", [&o](const std::string& t) { parse_device_weights(t, o); },
      "device speeds of the LPT: " + kDeviceWeightChoices.help(), "measured");
}

// The integration and its error (docs/accuracy.md), and the walk's limits.
void add_accuracy_options(CLI::App* render, RenderOptions& o) {
  add_parsed(
      render, "--integrator",
      [&o](const std::string& t) { o.integrator = parse_integrator(t, o.integrator.tolerance); },
      "emission-absorption rule (docs/accuracy.md): " + kIntegratorChoices.help(), "auto");
  add_choice(render, o.traversal, kTraversalChoices, "exit test");
  render->add_option("--tolerance", o.integrator.tolerance,
                     "bound on every pixel's RGBA error (auto); alone, it also picks precision "
                     "and cut-off");
  render->add_option("--virtual-devices", o.virtual_devices,
                     "also schedule each frame onto P simulated devices and report their "
                     "imbalance (0: none)");
  render->add_option("--cutoff", o.cutoff,
                     "early ray termination at this transmittance (default: --tolerance / 10)");
  render->add_option("--step-cap", o.step_cap,
                     "steps per ray before it counts as lost (0: tets + 16)");
}

void add_output_options(CLI::App* render, RenderOptions& o) {
  render->add_option("--seed", o.seed, "seed of --assign random");
  render->add_option("--timeout", o.timeout,
                     "seconds to wait for a rank, or for a frame's render in one process (OpenCL, "
                     "or any backend when given), before stopping the job");
  render->add_flag("--strict", o.strict, "a frame with lost rays ends the run with exit code 1");
  render->add_option("--out", o.out,
                     "image: .exr, .png or .ppm (%04d numbers frames; a missing folder is "
                     "created, with a note); without it nothing is written");
  render->add_flag("--half", o.half, "EXR output in 16-bit half channels");
  render->add_flag("--legend", o.legend,
                   "draw a colour legend into the images: the field's name and range beside "
                   "the colour bar, at the right (as ParaView's scalar bar)");
  render->add_option("--stats", o.stats, "statistics JSON");
  render->add_flag("--quiet", o.quiet, "no progress or summary");
  render->add_flag("--stats-tiles", o.stats_tiles,
                   "list every tile (rect, device, estimated and measured cost) in --stats");
}

}  // namespace

// What the command line said beyond the values: one side alone of the
// image (a square), the camera read as a whole, the accuracy options' one
// knob (apply_tolerance), the watchdog, a time series' still camera.
void finish_render_options(const CLI::App& render, const CameraOptionText& camera,
                           RenderOptions& o) {
  parse_size("", render.count("--width") > 0, render.count("--height") > 0, o);
  parse_camera_options(camera, o);
  AccuracyGiven given;
  given.tolerance = render.count("--tolerance") > 0;
  given.integrator = render.count("--integrator") > 0;
  given.precision = render.count("--precision") > 0;
  given.cutoff = render.count("--cutoff") > 0;
  apply_tolerance(o, given);
  o.timeout_given = render.count("--timeout") > 0;
  hold_series_camera(o, render.count("--stride") > 0);
}

void add_render_options(CLI::App* render, RenderOptions& o, CameraOptionText& camera) {
  render->option_defaults()->always_capture_default();
  add_source_options(render, o);
  add_view_options(render, o, camera);
  add_path_options(render, o);
  add_planning_options(render, o);
  add_accuracy_options(render, o);
  add_output_options(render, o);
}

RenderOptions parse_render_arguments(const std::vector<std::string>& args) {
  CLI::App render{"pray render"};
  RenderOptions o;
  CameraOptionText camera;
  add_render_options(&render, o, camera);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them from the back
  try {
    render.parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw InputError(e.what());
  }
  finish_render_options(render, camera, o);
  return o;
}

std::vector<std::string> render_option_names() {
  CLI::App render{"pray render"};
  RenderOptions o;
  CameraOptionText camera;
  add_render_options(&render, o, camera);
  std::vector<std::string> names;
  const auto add = [&names](const CLI::App& command) {
    for (const CLI::Option* option : command.get_options())
      for (const std::string& name : option->get_lnames())
        if (name != "help") names.push_back("--" + name);
  };
  add(render);
  for (const CLI::App* group : render.get_subcommands({})) add(*group);
  return names;
}

}  // namespace pray
