// host/app/main.cpp — the pray command line (docs/cli.md): render, info, compare.
#include <CLI/CLI.hpp>
#include <iostream>

#include "app/commands.h"
#include "mesh/scenes.h"
#include "optics/transfer_function.h"
#include "util/error.h"
#include "util/log.h"

namespace {

// The CLI's text for an option with a choice table: what it does, then its
// choices.
template <class Table>
std::string choice_help(const char* what, const Table& table) {
  return std::string(what) + ": " + table.help();
}

// "grey, rainbow, fire, bands, Cool to Warm, ..." as --tf's help lists them.
std::string preset_list() {
  std::string list;
  for (const auto& name : pray::transfer_function_presets())
    list += (list.empty() ? "" : ", ") + name;
  return list;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pray;
  CLI::App app{"pray: parallel ray casting of unstructured tetrahedral meshes"};
  app.set_version_flag("--version", std::string("pray ") + PRAY_VERSION);
  app.require_subcommand(1);

  RenderOptions ro;
  std::string size, rotate = "0,0,0", background = "0,0,0", backend = "auto", precision = "float",
                    tiles = "adaptive", assign = "makespan", projection = "quadtree",
                    cost = "steps", device_weights = "equal", integrator = "auto",
                    traversal = "watertight";
  double tolerance = 1e-3;
  auto* render = app.add_subcommand("render", "render a mesh or a built-in scene");
  render->option_defaults()->always_capture_default();
  auto* src = render->add_option_group("source");
  src->add_option("--mesh", ro.mesh_path,
                  "mesh file (.off, .vtk, .vtu, .pvtu, .node/.ele) or time series (.pvd, "
                  "'run_%04d.vtu')");
  src->add_option("--scene", ro.scene,
                  "built-in scene: cube:N, shell:N, post:N, demo (scene:NAME as info spells it, "
                  "too)");
  src->require_option(1);
  render->add_option("--field", ro.field, "scalar field (VTK point- or cell-data array name)");
  render->add_flag("--cell-to-point", ro.cell_to_point,
                   "cell data averaged onto the points (ParaView's Cell Data to Point Data)");
  std::string range;
  render->add_option("--range", range,
                     "LO,HI: the transfer function spans LO..HI (values outside clamp)");
  render->add_flag("--repair", ro.repair,
                   "drop degenerate, non-manifold and folded cells, merge coincident vertices, "
                   "with a warning");
  render->add_option("--size", size, "image size: N (N x N) or WxH")->default_str("512");
  render->add_option("--width", ro.width, "image width (alone: a square image)");
  render->add_option("--height", ro.height, "image height (alone: a square image)");
  render->add_option("--rotate", rotate,
                     "RX,RY,RZ: rotation angles in degrees about x, y and z of the fitted view, "
                     "applied in that order (P Rx Ry Rz, eq. 3.4)");
  CameraOptionText camera;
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
  render->add_option("--frames", ro.frames, "frames of the animation path");
  render->add_option("--stride", ro.stride,
                     "degrees added to RY per frame (with a camera: orbit about view up); a time "
                     "series holds the camera still unless given");
  render->add_option("--tf", ro.tf,
                     "transfer function: a preset (" + preset_list() +
                         "; any case, spaces or dashes), a ParaView colour-map .json or a .tf "
                         "file (docs/cli.md)");
  render->add_option("--density", ro.density,
                     "extinction scale: the transfer function's extinction times this");
  render->add_option("--opacity-unit-distance", ro.opacity_unit_distance,
                     "world length the extinction is given per (ParaView's Scalar Opacity Unit "
                     "Distance); 0: the mesh's diagonal over the cube root of its tets");
  std::string cull = "on";
  render->add_option("--cull", cull, choice_help("culling", kCullChoices));
  render->add_option("--background", background,
                     "colour under 8-bit outputs: a name (black, white, grey, paraview, ...), "
                     "#rrggbb or R,G,B in [0, 1]");
  render->add_option("--backend", backend, choice_help("renderer", kBackendChoices));
  std::string variant = "auto";
  render->add_option("--variant", variant, choice_help("OpenCL traversal kernel", kVariantChoices));
  render->add_flag("--calibrate", ro.calibrate,
                   "--backend auto: race the paths again instead of taking the cached choice");
  render->add_option("--devices", ro.devices,
                     "rendering devices per rank (0: a cpu worker per CPU this process may use, "
                     "or every OpenCL device)");
  render->add_option("--precision", precision, choice_help("arithmetic", kPrecisionChoices));
  render->add_option("--tiles", tiles, "adaptive (quadtree, section 4.1.1) | regular:N (N x N)");
  render->add_option("--tile-split-ratio,--p", ro.p,
                     "the adaptive tiles' stopping ratio: the critical tile cost stops falling "
                     "once one step multiplies the tiles' density by this (p of eq. 4.9)");
  render->add_option("--assign", assign, choice_help("tiles to devices", kAssignChoices));
  render->add_option("--projection", projection,
                     choice_help("boundary face projection", kProjectionChoices));
  render->add_option("--cost", cost, choice_help("per-pixel cost estimate", kCostChoices));
  std::string estimate = "warp";
  render->add_option("--estimate", estimate, choice_help("next frame's cost", kEstimateChoices));
  render->add_flag("--pipeline", ro.pipeline,
                   "plan frame k+1 from frame k-1's costs and send it before frame k is merged: "
                   "MPI leaders never wait for the master");
  render->add_option("--device-weights", device_weights,
                     choice_help("device speeds of the LPT", kDeviceWeightChoices));
  render->add_option(
      "--integrator", integrator,
      choice_help("emission-absorption rule (docs/accuracy.md)", kIntegratorChoices));
  render->add_option("--traversal", traversal, choice_help("exit test", kTraversalChoices));
  render->add_option("--tolerance", tolerance,
                     "bound on every pixel's RGBA error (auto); alone, it also picks precision "
                     "and cut-off");
  render->add_option("--virtual-devices", ro.virtual_devices,
                     "also schedule each frame onto P simulated devices and report their "
                     "imbalance (0: none)");
  render->add_option("--cutoff", ro.cutoff,
                     "early ray termination at this transmittance (default: --tolerance / 10)");
  render->add_option("--step-cap", ro.step_cap,
                     "steps per ray before it counts as lost (0: tets + 16)");
  render->add_option("--seed", ro.seed, "seed of --assign random");
  render->add_option("--timeout", ro.timeout,
                     "seconds to wait for a rank, or for a frame's render in one process (OpenCL, "
                     "or any backend when given), before stopping the job");
  render->add_flag("--strict", ro.strict, "a frame with lost rays ends the run with exit code 1");
  render->add_option("--out", ro.out,
                     "image: .exr, .png or .ppm (%04d numbers frames; a missing folder is "
                     "created, with a note); without it nothing is written");
  render->add_flag("--half", ro.half, "EXR output in 16-bit half channels");
  render->add_flag("--legend", ro.legend,
                   "draw a colour legend into the images: the field's name and range beside "
                   "the colour bar, at the right (as ParaView's scalar bar)");
  render->add_option("--stats", ro.stats, "statistics JSON");
  render->add_flag("--quiet", ro.quiet, "no progress or summary");
  render->add_flag("--stats-tiles", ro.stats_tiles,
                   "list every tile (rect, device, estimated and measured cost) in --stats");

  std::string info_path, info_field, info_mesh, info_scene;
  bool info_repair = false, info_list_fields = false;
  auto* info = app.add_subcommand("info", "mesh statistics as JSON");
  info->option_defaults()->always_capture_default();
  auto* info_src = info->add_option_group("source");
  info_src->add_option("path", info_path,
                       "anything render's --mesh reads (a file, a .pvd or 'run_%04d.vtu' series: "
                       "its files and the first one's mesh), or scene:NAME[:RES]");
  info_src->add_option("--mesh", info_mesh, "as render's --mesh");
  info_src->add_option("--scene", info_scene, "as render's --scene: cube:N, shell:N, post:N, demo");
  info_src->require_option(1);
  info->add_option("--field", info_field, "scalar field (point- or cell-data array name)");
  info->add_flag("--repair", info_repair, "apply --repair first");
  std::string info_tf;
  double info_density = 1.0;
  info->add_option("--tf", info_tf,
                   "also report what this transfer function lets --cull drop (preset or file)");
  info->add_option("--density", info_density, "extinction scale of --tf");
  info->add_flag("--list-fields", info_list_fields,
                 "one line per data array: point|cell NAME components min max");

  std::string cmp_a, cmp_b;
  CompareOptions cmp;
  auto* compare = app.add_subcommand(
      "compare",
      "RMSE, max error, PSNR between two images as JSON; with --max-rmse or --max-abs, exit 0 "
      "when within them, 1 when beyond");
  compare->add_option("a", cmp_a, "image (.exr, .png, .ppm)")->required();
  compare->add_option("b", cmp_b, "image of the same size")->required();
  compare->add_option("--max-rmse", cmp.max_rmse,
                      "largest RMSE (RGBA, over all pixels) counted as equal: beyond it, exit 1");
  compare->add_option("--max-abs", cmp.max_abs,
                      "largest difference of any channel of any pixel counted as equal: beyond "
                      "it, exit 1");
  compare->add_option("--diff", cmp.diff,
                      "write |A - B| as an image (.exr: per channel; .png/.ppm: scaled so the "
                      "largest difference is white)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    log_error(e.what());
    return kExitBadInput;
  }

  try {
    if (*render) {
      parse_size(size, render->count("--width") > 0, render->count("--height") > 0, ro);
      if (!range.empty()) parse_range(range, ro);
      ro.rotate = parse_angles(rotate);
      parse_camera_options(camera, ro);
      ro.background = parse_colour(background);
      ro.backend = kBackendChoices.parse(backend);
      ro.variant = kVariantChoices.parse(variant);
      ro.cull = kCullChoices.parse(cull);
      ro.precision = kPrecisionChoices.parse(precision);
      ro.regular_tiles = parse_tiles(tiles);
      ro.assign = kAssignChoices.parse(assign);
      ro.projection = kProjectionChoices.parse(projection);
      ro.cost = kCostChoices.parse(cost);
      ro.warp_estimate = kEstimateChoices.parse(estimate);
      parse_device_weights(device_weights, ro);
      ro.integrator = parse_integrator(integrator, tolerance);
      AccuracyGiven given;
      given.tolerance = render->count("--tolerance") > 0;
      given.integrator = render->count("--integrator") > 0;
      given.precision = render->count("--precision") > 0;
      given.cutoff = render->count("--cutoff") > 0;
      apply_tolerance(ro, given);
      ro.traversal = kTraversalChoices.parse(traversal);
      ro.timeout_given = render->count("--timeout") > 0;
      hold_series_camera(ro, render->count("--stride") > 0);
      return run_render(ro);
    }
    if (*info) {
      const std::string path = !info_mesh.empty()    ? info_mesh
                               : !info_scene.empty() ? "scene:" + scene_name(info_scene)
                                                     : info_path;
      return run_info(path, info_field, info_repair, info_tf, info_density, info_list_fields);
    }
    if (*compare) {
      if (compare->count("--max-rmse") && !(cmp.max_rmse >= 0))
        throw InputError("--max-rmse: must be >= 0");
      if (compare->count("--max-abs") && !(cmp.max_abs >= 0))
        throw InputError("--max-abs: must be >= 0");
      return run_compare(cmp_a, cmp_b, cmp);
    }
  } catch (const std::exception& e) {
    log_error(e.what());
    return exit_code_of(e);
  }
  return kExitFailure;
}
