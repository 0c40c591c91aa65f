#include "app/stats.h"

#include <stdexcept>

#include "app/render_options.h"
#include "schedule/schedule.h"
#include "util/atomic_file.h"
#include "util/text_reader.h"

namespace pray {
namespace {
template <class T>
nlohmann::json optional_json(const std::optional<T>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}
}  // namespace

nlohmann::json mesh_json(const TetMesh& mesh) {
  using nlohmann::json;
  return json{{"source", mesh.source},
              {"field", mesh.field.empty() ? json(nullptr) : json(mesh.field)},
              {"field_association", mesh.field.empty()        ? json(nullptr)
                                    : mesh.tet_scalar.empty() ? json("point")
                                                              : json("cell")},
              {"vertices", mesh.vertices.size()},
              {"tets", mesh.tets.size()},
              {"external_faces", mesh.external_faces.size()},
              {"bounds", {{"min", mesh.bounds.lo}, {"max", mesh.bounds.hi}}},
              {"scalar_range", {mesh.scalar_min, mesh.scalar_max}},
              // the values the transfer function's s = 0 and 1 stand for
              {"transfer_range", {mesh.range_lo, mesh.range_hi}},
              {"bytes_per_tet", mesh.bytes_per_tet()},
              {"reoriented_tets", mesh.report.reoriented_tets},
              {"degenerate_tets", mesh.report.degenerate_tets},
              {"non_manifold_faces", mesh.report.non_manifold_faces},
              {"folded_tets", mesh.report.folded_tets},
              {"twisted_hexahedra", mesh.report.twisted_hexahedra},
              {"coincident_vertices", mesh.report.coincident_vertices},
              {"coincident_faces", mesh.report.coincident_faces},
              {"merged_vertices", mesh.report.merged_vertices},
              {"dropped_tets", mesh.report.dropped_tets}};
}

nlohmann::json cull_json(const CullReport& c, const TetMesh& whole) {
  using nlohmann::json;
  if (!c.enabled) return json{{"enabled", false}};
  const double all = double(whole.tets.size());
  return json{{"enabled", true},
              {"visible_tets", c.visible_tets},
              {"visible_fraction", all > 0 ? double(c.visible_tets) / all : 0.0},
              {"boundary_faces", c.boundary_faces},
              {"build_ms", c.build_ms}};
}

PlanStats plan_stats(const FramePlan& plan) {
  PlanStats p;
  p.tiles = int(plan.tiles.size());
  p.quadtree_height = plan.quadtree_height;
  p.critical_w = plan.critical_w;
  p.critical_rounds = plan.rounds;
  p.decomposition_ms = plan.decomposition_ms;
  p.distribution_ms = plan.distribution_ms;
  p.visibility_ms = plan.visibility_ms;
  p.warp_ms = plan.warp_ms;
  p.cell_side = plan.cells.side;
  return p;
}

std::vector<TileStats> tile_stats(const FramePlan& plan, const FrameObservation& seen) {
  std::vector<TileStats> list(plan.tiles.size());
  for (size_t t = 0; t < plan.tiles.size(); ++t) {
    list[t].rect = plan.tiles[t];
    list[t].estimated_cost = plan.costs[t];
    list[t].measured_cost = seen.measured_costs[t];
  }
  for (size_t d = 0; d < plan.assignment.size(); ++d)
    for (const int t : plan.assignment[d]) list[size_t(t)].device = int(d);
  return list;
}

double FrameStats::load_imbalance() const {
  std::vector<double> device_ms;
  for (const auto& d : counters.devices) device_ms.push_back(d.render_ms);
  return pray::load_imbalance(device_ms);
}

namespace {

// Where the frame's time went, by phase (section 5.2), from the modules
// that timed each phase.
nlohmann::json times_json(const FrameStats& f) {
  return {{"decomposition", f.plan.decomposition_ms},
          {"distribution", f.plan.distribution_ms + f.exchange.distribution},
          {"rotation", f.counters.rotation_ms},
          {"projection", f.counters.projection_ms},
          {"render", f.counters.render_ms},
          {"encode", f.exchange.encode},
          {"send", f.exchange.send},
          {"merge", f.exchange.merge},
          {"plan_critical", f.plan_critical_ms},
          {"total", f.total_ms}};
}

nlohmann::json devices_json(const std::vector<DeviceReport>& devices) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& d : devices)
    list.push_back({{"rank", d.rank},
                    {"device", d.device},
                    {"tiles", d.tiles},
                    {"estimated_cost", d.estimated_cost},
                    {"projection_ms", d.projection_ms},
                    {"render_ms", d.render_ms},
                    {"steps", d.steps}});
  return list;
}

void add_plan(nlohmann::json& j, const PlanStats& p) {
  j["tiles"] = p.tiles;
  j["quadtree_height"] = optional_json(p.quadtree_height);
  j["critical_w"] = optional_json(p.critical_w);
  j["critical_rounds"] = p.critical_rounds;
  j["visibility_ms"] = p.visibility_ms;
  j["warp_ms"] = p.warp_ms;
  j["cell_side"] = p.cell_side;
}

void add_observation(nlohmann::json& j, const FrameObservation& seen) {
  j["estimate_error"] = optional_json(seen.estimate_error);
  j["tile_cost_stddev_vs_regular32"] = optional_json(seen.tile_cost_stddev_vs_regular32);
  j["virtual_load_imbalance"] = optional_json(seen.virtual_load_imbalance);
  if (!seen.virtual_loads.empty()) {
    j["virtual_device_loads"] = seen.virtual_loads;
    j["virtual_device_pixels"] = seen.virtual_pixels;
  }
}

void add_counters(nlohmann::json& j, const FrameStats& f) {
  const FrameCounters& c = f.counters;
  j["rays"] = c.rays;
  j["steps"] = c.steps;
  j["lost_rays"] = c.lost_rays;
  j["degenerate_rays"] = c.degenerate_rays;
  j["terminated_rays"] = c.terminated_rays;
  j["entries"] = c.entries;
  j["split_regions"] = c.split_regions;
  j["steps_per_second"] = c.render_ms > 0 ? double(c.steps) / (c.render_ms / 1e3) : 0.0;
  if (f.integrator_mix)
    j["integration"] = {{"midpoint_pieces", c.cheap_pieces}, {"exact_pieces", c.exact_pieces}};
  // The largest pixel error bound reached (docs/accuracy.md, "The per-pixel
  // tolerance"), where the integrator has one.
  j["pixel_error_bound"] =
      f.error_bounded ? nlohmann::json(c.error_bound) : nlohmann::json(nullptr);
  j["devices"] = devices_json(c.devices);
}

void add_exchange(nlohmann::json& j, const ExchangeTimes& e, int64_t rays, bool pipelined) {
  j["message_bytes"] = optional_json(e.message_bytes);
  // a frame's messages over the pixels with a ray: what the gather costs a
  // busy pixel of the image
  if (e.message_bytes && rays > 0)
    j["message_bytes_per_busy_pixel"] = double(*e.message_bytes) / double(rays);
  j["cells_ms"] = e.cells;
  j["raw_bytes"] = e.raw_bytes;
  if (e.message_chunks) j["message_chunks"] = *e.message_chunks;
  if (e.merged_while_rendering) j["merged_while_rendering"] = *e.merged_while_rendering;
  if (!e.ranks.empty()) {
    nlohmann::json ranks = nlohmann::json::array();
    for (size_t r = 0; r < e.ranks.size(); ++r) {
      const RankPhases& p = e.ranks[r];
      ranks.push_back({{"rank", r},
                       {"wait_ms", p.wait_ms},
                       {"render_ms", p.render_ms},
                       {"encode_ms", p.encode_ms},
                       {"send_ms", p.send_ms},
                       {"rays", p.rays}});
    }
    j["ranks"] = std::move(ranks);
  }
  if (pipelined) j["plan_ahead_ms"] = e.plan_ahead;
}

nlohmann::json tiles_json(const std::vector<TileStats>& tiles) {
  nlohmann::json list = nlohmann::json::array();
  for (const TileStats& t : tiles)
    list.push_back({{"rect", {t.rect.x0, t.rect.y0, t.rect.x1, t.rect.y1}},
                    {"device", t.device},
                    {"estimated_cost", t.estimated_cost},
                    {"measured_cost", t.measured_cost}});
  return list;
}

nlohmann::json series_json(const SeriesFrameStats& s) {
  return {{"file", s.file},
          {"time", s.time},
          {"mesh", s.built ? "built" : "scalars only"},
          {"load_ms", s.load_ms}};
}

}  // namespace

nlohmann::json frame_json(const FrameStats& f) {
  using nlohmann::json;
  json j{{"index", f.index},          {"angles", {f.angles.rx, f.angles.ry, f.angles.rz}},
         {"width", f.width},          {"height", f.height},
         {"times_ms", times_json(f)}, {"load_imbalance", f.load_imbalance()},
         {"observe_ms", f.observe_ms}};
  add_plan(j, f.plan);
  add_observation(j, f.seen);
  add_counters(j, f);
  add_exchange(j, f.exchange, f.counters.rays, f.pipelined);
  if (f.camera) j["camera"] = camera_json(*f.camera);
  if (f.series) j["series"] = series_json(*f.series);
  if (f.tile_list) j["tile_list"] = tiles_json(*f.tile_list);
  if (f.write_ms) j["write_ms"] = *f.write_ms;
  return j;
}

nlohmann::json path_json(const PathChoice& p) {
  nlohmann::json rates = nlohmann::json::array();
  for (const auto& r : p.rates)
    rates.push_back({{"name", r.name}, {"msteps_per_s", r.msteps_per_s}, {"sample_ms", r.ms}});
  return {{"chosen", p.chosen},
          {"source", p.source},
          {"rates", rates},
          {"left_out", p.left_out},
          {"race_ms", p.race_ms}};
}

nlohmann::json stats_json(const nlohmann::json& config, const TetMesh& mesh,
                          const std::vector<FrameStats>& frames) {
  using nlohmann::json;
  json out{{"version", 1}, {"config", config}, {"mesh", mesh_json(mesh)}};
  json list = json::array();
  double total = 0, imbalance = 0;
  int imbalance_frames = 0;
  int64_t lost = 0;
  for (const auto& f : frames) {
    list.push_back(frame_json(f));
    total += f.total_ms;
    imbalance += f.load_imbalance(), ++imbalance_frames;
    lost += f.counters.lost_rays;
  }
  out["frames"] = list;
  out["summary"] = {{"frames", frames.size()},
                    {"mean_total_ms", frames.empty() ? 0.0 : total / double(frames.size())},
                    {"mean_load_imbalance",
                     imbalance_frames ? json(imbalance / imbalance_frames) : json(nullptr)},
                    {"lost_rays", lost}};
  return out;
}

namespace {

nlohmann::json with_valid_utf8(const nlohmann::json& v) {
  if (v.is_string()) return text::valid_utf8(v.get_ref<const std::string&>());
  if (v.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& e : v) out.push_back(with_valid_utf8(e));
    return out;
  }
  if (v.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (auto it = v.begin(); it != v.end(); ++it)
      out[text::valid_utf8(it.key())] = with_valid_utf8(it.value());
    return out;
  }
  return v;
}

}  // namespace

std::string json_text(const nlohmann::json& value, int indent) {
  return with_valid_utf8(value).dump(indent);
}

void write_json(const std::string& path, const nlohmann::json& value) {
  try {
    const std::string text = json_text(value, 2) + "\n";
    AtomicFile file(path);
    file.write(text.data(), text.size());
    file.commit();
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot write " + path + ": " + e.what());
  }
}

}  // namespace pray
