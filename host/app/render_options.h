// host/app/render_options.h — every option of `pray render` (docs/cli.md), parsed
// and checked.  Owns: defaults, the choice tables of the options that name
// one of a few values (choices.h: read by the CLI's help and validation, by
// config_json() and by the summary line), validation with one-line errors,
// and the "config" object of stats.json (every option in force).
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/choices.h"
#include "optics/transfer_function.h"
#include "render/frame.h"
#include "schedule/schedule.h"
#include "tiling/cost_map.h"
#include "view/camera.h"

namespace pray {

// --backend: auto picks opencl when a platform exists, else cpu.
enum class BackendChoice { Auto, OpenCl, Cpu, Reference };
// --variant: the OpenCL traversal kernel, rays in a work-item's vector lanes
// or one ray a work-item; auto: whichever the race (--backend auto) or the
// backend's default (lanes) picks.
enum class KernelVariant { Auto, Lanes, Ray };
// --device-weights: LPT with equal devices, with each device's measured
// throughput of the last frame, or with the given relative speeds.
enum class DeviceWeighting { Equal, Measured, Given };

extern const ChoiceTable<BackendChoice, 4> kBackendChoices;
extern const ChoiceTable<KernelVariant, 3> kVariantChoices;
extern const ChoiceTable<bool, 2> kCullChoices;
extern const ChoiceTable<bool, 2> kEstimateChoices;
extern const ChoiceTable<Precision, 2> kPrecisionChoices;
extern const ChoiceTable<Assignment, 2> kAssignChoices;
extern const ChoiceTable<ProjectionScheme, 3> kProjectionChoices;
extern const ChoiceTable<CostMeasure, 2> kCostChoices;
extern const ChoiceTable<DeviceWeighting, 3> kDeviceWeightChoices;
extern const ChoiceTable<int, 2> kTraversalChoices;   // PRAY_TRAVERSAL_*
extern const ChoiceTable<int, 5> kIntegratorChoices;  // PRAY_INTEGRATOR_* (":K", ":N" apart)

struct RenderOptions {
  std::string mesh_path, scene, field;
  bool cell_to_point = false;  // --cell-to-point: cell data averaged onto the points
  // --range LO,HI: the transfer function's [0, 1] spans LO..HI (values
  // outside take its end values) instead of the field's own range.
  bool has_range = false;
  double range_lo = 0, range_hi = 1;
  bool repair = false;
  int width = 512, height = 512;
  ViewAngles rotate;
  // --camera FILE.pvcc and --camera-*: an explicit vtkCamera instead of the
  // fitted view (the options override the file's fields).
  std::string camera_file;
  CameraRequest camera;
  int frames = 1;
  double stride = 2.0;
  std::string tf = kDefaultTransferFunction;
  double density = 1.0;
  // --opacity-unit-distance: the length the transfer function's extinction
  // is given per (optics/opacity_unit.h); 0: the mesh's default.
  double opacity_unit_distance = 0;
  std::array<float, 3> background{0, 0, 0};
  BackendChoice backend = BackendChoice::Auto;
  KernelVariant variant = KernelVariant::Auto;
  bool calibrate = false;  // race the paths again, not taking the cached choice
  bool cull = true;        // walk only the tets the transfer function can see
  int devices = 0;         // 0 = backend default
  Precision precision = Precision::Float;
  int regular_tiles = 0;  // --tiles: 0 = adaptive, N = regular:N
  double p = 2.9;
  Assignment assign = Assignment::Makespan;
  ProjectionScheme projection = ProjectionScheme::Quadtree;
  CostMeasure cost = CostMeasure::Steps;  // per-pixel cost of the estimate
  DeviceWeighting device_weights = DeviceWeighting::Measured;
  std::vector<double> given_weights;  // --device-weights W1,W2,...: one per device
  bool warp_estimate = true;          // --estimate warp | last
  // --pipeline: frame k+1 planned (from frame k-1's costs) and sent before
  // frame k is merged, so that leaders never wait for the master's merge
  bool pipeline = false;
  IntegratorConfig integrator;
  int traversal = PRAY_TRAVERSAL_WATERTIGHT;
  int virtual_devices = 0;
  double cutoff = 1e-4;  // a tenth of --tolerance unless --cutoff (apply_tolerance)
  // What apply_tolerance chose for --tolerance and why, for the summary line
  // ("" when the options were not given on a command line).
  std::string accuracy_choice;
  int64_t step_cap = 0;  // steps per ray before it counts as lost (0: tets + 16)
  std::string out, stats;
  bool legend = false;  // --legend: a colour legend drawn into the images (io/legend.h)
  bool half = false;    // EXR: 16-bit half channels (and half sub-image payloads)
  bool quiet = false;
  bool stats_tiles = false;  // include every tile (rect, device, costs) in stats.json
  uint64_t seed = 1;
  double timeout = 600;        // longest wait for a rank's message, or for a frame's render (s)
  bool timeout_given = false;  // --timeout on the command line: every backend is watched
  bool strict = false;         // a frame with lost rays ends the run (exit 1)

  // The config object of stats.json; `backend_used` is the backend that
  // rendered (what --backend auto chose).
  nlohmann::json config_json(const std::string& backend_used) const;
};

// Parsers for option values; throw InputError with one line naming the option.
ViewAngles parse_angles(const std::string& text);
// --background: a name (black, white, grey/gray, red, green, blue, cyan,
// magenta, yellow, paraview: ParaView's default 0.32,0.34,0.43), #rrggbb,
// #rgb or R,G,B in [0, 1].
std::array<float, 3> parse_colour(const std::string& text);
// --size N (N x N) or WxH into width and height; without --size, --width or
// --height alone makes a square.  Both --size and --width/--height: an error.
void parse_size(const std::string& size, bool width_given, bool height_given,
                RenderOptions& options);
IntegratorConfig parse_integrator(const std::string& text, double tolerance);
int parse_tiles(const std::string& text);  // "adaptive" -> 0, "regular:N" -> N
// "equal", "measured" or "W1,W2,..." (positive speeds) into the options.
void parse_device_weights(const std::string& text, RenderOptions& options);
// --range "LO,HI" (finite, LO < HI) into options.
void parse_range(const std::string& text, RenderOptions& options);
// The camera options as given (empty: not given) into options.camera: the
// file's camera (view/camera_file.h), then each option over it.  A view
// angle makes the view perspective, a parallel scale parallel; giving both
// is an error.
struct CameraOptionText {
  std::string file, position, focal_point, view_up, view_angle, parallel_scale;
};
void parse_camera_options(const CameraOptionText& text, RenderOptions& options);
void validate(RenderOptions& options);
// Every check of validate() but the source's (--mesh or --scene): the
// options of a caller that brings its own mesh (renderer.h).
void validate_rendering(RenderOptions& options);
// A time series (--mesh run.pvd or 'run_%04d.vtu') holds the camera still
// unless --stride was given: its frames are the files' times, not a path.
void hold_series_camera(RenderOptions& options, bool stride_given);
// stats.json's record of a vtkCamera.
nlohmann::json camera_json(const ViewCamera& camera);

// Which of the accuracy options the command line gave.
struct AccuracyGiven {
  bool tolerance = false, integrator = false, precision = false, cutoff = false;
};
// --tolerance E, a bound on every pixel's RGBA error (docs/accuracy.md, "The
// per-pixel tolerance"), as the one knob: the cut-off, unless given, is E / 10
// (its share of the budget); with no --integrator and no --precision, float
// unless E is under float's rounding (kFloatTolerance), then double.  With
// auto, a --cutoff that is not below E is refused: the light it leaves behind
// would spend the whole budget.  Records the choice in accuracy_choice.
void apply_tolerance(RenderOptions& options, const AccuracyGiven& given);
// The smallest --tolerance float meets: a pixel's rounding in float stays
// well under it (docs/accuracy.md); below it the one knob takes double.
constexpr double kFloatTolerance = 1e-5;

// "auto", "linear:4", "preintegrated:256", ... as --integrator takes it.
std::string integrator_label(const IntegratorConfig& c);
// "adaptive" or "regular:N".
std::string tiles_label(int regular_tiles);

}  // namespace pray
