#include "app/render_setup.h"

#include <cstdlib>
#include <filesystem>

#include "mesh/scenes.h"
#include "optics/opacity_unit.h"
#include "render/render_memory.h"
#include "util/error.h"
#include "util/log.h"
#include "util/memory.h"
#include "util/text_reader.h"
#include "util/timer.h"

namespace pray {
namespace {

OpenClOptions opencl_options(const RenderOptions& o, bool lanes) {
  OpenClOptions cl;
  cl.devices = o.devices;
  cl.precision = o.precision;
  cl.vector_lanes = lanes;
  if (const char* extra = std::getenv("PRAY_OPENCL_BUILD_OPTIONS")) cl.extra_build_options = extra;
  return cl;
}

// Whether the lanes kernel covers these frames (else the opencl backend
// walks one ray a work-item whatever its variant): float, the watertight
// walk, the constant or auto integrator, point data.
bool lanes_apply(const RenderOptions& o, const TetMesh& mesh) {
  return o.precision == Precision::Float && o.traversal == PRAY_TRAVERSAL_WATERTIGHT &&
         (o.integrator.kind == PRAY_INTEGRATOR_AUTO ||
          o.integrator.kind == PRAY_INTEGRATOR_CONSTANT) &&
         mesh.tet_scalar.empty();
}

// The paths --backend and --variant leave open, fastest first where known.
std::vector<PathCandidate> path_candidates(const RenderOptions& o, const TetMesh& mesh) {
  std::vector<PathCandidate> c;
  const bool any_backend = o.backend == BackendChoice::Auto;
  const bool any_variant = o.variant == KernelVariant::Auto;
  if (o.backend == BackendChoice::Reference)
    return {{"reference", [&] { return make_reference_backend(o.devices); }}};
  if ((any_backend && any_variant) || o.backend == BackendChoice::Cpu)
    c.push_back({"cpu", [&] { return make_cpu_backend(o.devices); }});
  if (any_backend || o.backend == BackendChoice::OpenCl) {
    const bool lanes_here = lanes_apply(o, mesh);
    // opencl's default variant is lanes: asked for explicitly, it is not
    // raced.
    const bool race_variants = any_backend && any_variant && lanes_here;
    if (o.variant == KernelVariant::Lanes || (any_variant && lanes_here))
      c.push_back({"opencl-lanes", [&] { return make_opencl_backend(opencl_options(o, true)); }});
    if (o.variant == KernelVariant::Ray || race_variants || (any_variant && !lanes_here))
      c.push_back({"opencl-ray", [&] { return make_opencl_backend(opencl_options(o, false)); }});
  }
  return c;
}

// --backend auto: the fastest path here (render/calibration.h), raced on the
// first frame's sample once and cached; opencl that cannot run here leaves
// the cpu backend with one warning.  An explicit --backend opencl without a
// platform is bad input (exit 2); kernels that fail to build always fall
// back to cpu with one warning.
PathChoice select_backend(const RenderOptions& o, const FrameContext& first_frame) {
  const std::vector<PathCandidate> candidates = path_candidates(o, *first_frame.mesh);
  const bool raced = candidates.size() > 1;
  try {
    PathChoice p = choose_path(first_frame, o.devices, candidates, !o.calibrate);
    if (!raced) p.source = "asked";
    for (const auto& why : p.left_out)
      if (p.chosen == "cpu" && why.rfind("opencl", 0) == 0) {
        log_warning(why.substr(why.find(": ") + 2) + "; using the cpu backend");
        break;
      }
    return p;
  } catch (const BackendUnavailable& e) {
    if (o.backend == BackendChoice::OpenCl && e.reason() == BackendUnavailable::Reason::NoPlatform)
      throw InputError(std::string("--backend opencl: ") + e.what());
    log_warning(std::string(e.what()) + "; using the cpu backend");
  }
  PathChoice p;
  p.backend = make_cpu_backend(o.devices);
  p.chosen = "cpu";
  p.source = "fallback";
  return p;
}

// The extinction per world unit is the transfer function's per opacity unit
// distance, times --density, over the unit (optics/opacity_unit.h).
FrameSettings frame_settings(const RenderOptions& o, double opacity_unit) {
  FrameSettings f;
  f.density = o.density / opacity_unit;
  f.integrator = o.integrator;
  f.traversal = o.traversal;
  f.precision = o.precision;
  f.projection = o.projection;
  f.cutoff = o.cutoff;
  f.step_cap = o.step_cap;
  return f;
}

// The walked sub-mesh (render/frame_context.h), timed, into `walked`; the
// mesh the frames walk: `walked`, or `mesh` itself when every tet is visible.
const TetMesh* cull_invisible(const TetMesh& mesh, const FrameContext& ctx, TetMesh& walked,
                              CullReport& report) {
  const auto t0 = Clock::now();
  std::optional<TetMesh> visible = visible_submesh(mesh, ctx);
  if (visible)
    walked = std::move(*visible);
  else
    walked = TetMesh{};
  const TetMesh& w = visible ? walked : mesh;
  report.enabled = true;
  report.visible_tets = int64_t(w.tets.size());
  report.boundary_faces = int64_t(w.external_faces.size());
  report.build_ms = ms_since(t0);
  return &w;
}

// The colour legend of --legend: the field's name and the range the
// transfer function spans, its colours (as rendered) from bottom to top.
Legend legend_of(const RenderOptions& o, const TetMesh& mesh, const TransferFunction& tf) {
  Legend l;
  l.title = mesh.field;
  l.lo = mesh.range_lo, l.hi = mesh.range_hi;
  const std::string ext = std::filesystem::path(o.out).extension().string();
  if (ext != ".exr") l.background = o.background;
  constexpr int kSteps = 256;
  for (int k = 0; k < kSteps; ++k) {
    const Rgb c = tf.colour_at(double(k) / (kSteps - 1));
    l.colours.push_back({float(c[0]), float(c[1]), float(c[2])});
  }
  return l;
}

}  // namespace

FieldRequest field_request(const RenderOptions& o) {
  FieldRequest field;
  field.name = o.field;
  field.cell_to_point = o.cell_to_point;
  return field;
}

BuildOptions build_options(const RenderOptions& o) {
  BuildOptions build{o.repair, false};
  build.has_range = o.has_range;
  build.range_lo = o.range_lo, build.range_hi = o.range_hi;
  return build;
}

TetMesh build_loaded(const RenderOptions& o, RawMesh raw, BuildMap* map) {
  check_build_memory(raw);
  return build_mesh(std::move(raw), build_options(o), map);
}

TetMesh load_mesh(const RenderOptions& o, BuildMap* map) {
  return build_loaded(
      o, o.scene.empty() ? load_mesh_file(o.mesh_path, field_request(o)) : make_scene(o.scene),
      map);
}

void check_frame_memory(const RenderOptions& o, const RenderSetup& s) {
  RenderShape shape;
  shape.width = s.ctx.camera.width;
  shape.height = s.ctx.camera.height;
  shape.devices = s.backend->device_count();
  const TetMesh& walked = *s.ctx.mesh;
  shape.vertices = int64_t(walked.vertices.size());
  shape.tets = int64_t(walked.tets.size());
  shape.external_faces = int64_t(walked.external_faces.size());
  shape.double_precision = o.precision == Precision::Double;
  shape.opencl = s.backend->name() == "opencl";
  shape.project_all = o.projection == ProjectionScheme::All;
  check_render_memory(shape, s.mesh.source, available_memory());
}

Camera frame_camera(const RenderOptions& o, const RenderSetup& s, int f, ViewCamera* view) {
  if (!o.camera.any()) {
    const ViewAngles angles{o.rotate.rx, o.rotate.ry + f * o.stride, o.rotate.rz};
    return fit_camera(s.mesh, angles, o.width, o.height);
  }
  const ViewCamera v = orbit(s.view, f * o.stride);
  Camera c = view_camera(v, o.width, o.height);
  c.angles = {0, f * o.stride, 0};  // stats.json: the orbit so far
  if (view) *view = v;
  return c;
}

void prepare(const RenderOptions& o, RenderSetup& s) {
  if (!s.mesh.field.empty() && !o.has_range && !(s.mesh.scalar_max > s.mesh.scalar_min))
    log_info(s.mesh.source + ": field '" + s.mesh.field + "' is constant (" +
             text::format_real(s.mesh.scalar_min) +
             "): rendering it at the middle of the transfer function (--range LO,HI places it)");
  s.tf = load_transfer_function(o.tf, s.mesh.range_lo, s.mesh.range_hi);
  s.opacity_unit =
      o.opacity_unit_distance > 0 ? o.opacity_unit_distance : default_opacity_unit_distance(s.mesh);
  s.ctx = make_frame_context(s.mesh, s.tf, frame_settings(o, s.opacity_unit));
  if (o.legend) s.legend = legend_of(o, s.mesh, s.tf);
  if (o.cull) {
    s.ctx.mesh = cull_invisible(s.mesh, s.ctx, s.walked, s.cull);
  }
  s.base = s.ctx.mesh;
  if (o.camera.any()) {
    s.view = resolve_camera(o.camera, s.mesh, o.width, o.height);
    for (int f = 0; f < o.frames; ++f) frame_camera(o, s, f);  // every frame's, before any work
  }
  s.ctx.camera = frame_camera(o, s, 0);
  s.ctx.mesh = frame_mesh(*s.base, s.ctx.camera, s.clipped);
  s.path = select_backend(o, s.ctx);
  s.backend = std::move(s.path.backend);
}

void open_series(RenderOptions& o, std::optional<SeriesSource>& series) {
  series.emplace(o);
  if (o.frames != 1 && size_t(o.frames) != series->size())
    throw InputError("--frames " + std::to_string(o.frames) + ": " + o.mesh_path + " has " +
                     std::to_string(series->size()) + " files, one frame each");
  o.frames = int(series->size());
}

void remake_context(const RenderOptions& o, RenderSetup& setup, bool built) {
  if (built) {
    const Camera camera = setup.ctx.camera;
    setup.ctx = make_frame_context(setup.mesh, setup.tf, frame_settings(o, setup.opacity_unit));
    setup.ctx.camera = camera;
    setup.base = setup.ctx.mesh;
  }
  if (o.cull) {
    setup.ctx.mesh = cull_invisible(setup.mesh, setup.ctx, setup.walked, setup.cull);
    setup.base = setup.ctx.mesh;
  }
  if (built) check_frame_memory(o, setup);
}

SeriesFrameStats next_series_mesh(const RenderOptions& o, RenderSetup& setup, SeriesSource& series,
                                  int f) {
  const auto t0 = Clock::now();
  bool built = false;
  if (f > 0) {
    built = series.load(size_t(f), setup.mesh);
    remake_context(o, setup, built);
  }
  const SeriesFile& file = series.file(size_t(f));
  SeriesFrameStats stats;
  stats.file = file.path;
  stats.time = file.time;
  stats.built = f == 0 || built;
  stats.load_ms = f > 0 ? ms_since(t0) : setup.load_ms;
  return stats;
}

}  // namespace pray
