#include "app/stats.h"

#include <stdexcept>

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

nlohmann::json frame_json(const FrameStats& f) {
  using nlohmann::json;
  json devices = json::array();
  for (const auto& d : f.devices)
    devices.push_back({{"rank", d.rank},
                       {"device", d.device},
                       {"tiles", d.tiles},
                       {"estimated_cost", d.estimated_cost},
                       {"projection_ms", d.projection_ms},
                       {"render_ms", d.render_ms},
                       {"steps", d.steps}});
  json j{{"index", f.index},
         {"angles", {f.angles.rx, f.angles.ry, f.angles.rz}},
         {"width", f.width},
         {"height", f.height},
         {"tiles", f.tiles},
         {"quadtree_height", optional_json(f.quadtree_height)},
         {"critical_w", optional_json(f.critical_w)},
         {"times_ms",
          {{"decomposition", f.times.decomposition},
           {"distribution", f.times.distribution},
           {"rotation", f.times.rotation},
           {"projection", f.times.projection},
           {"render", f.times.render},
           {"encode", f.times.encode},
           {"send", f.times.send},
           {"merge", f.times.merge},
           {"plan_critical", f.times.plan_critical},
           {"total", f.times.total}}},
         {"load_imbalance", optional_json(f.load_imbalance)},
         {"virtual_load_imbalance", optional_json(f.virtual_load_imbalance)},
         {"tile_cost_stddev_vs_regular32", optional_json(f.tile_cost_stddev_vs_regular32)},
         {"estimate_error", optional_json(f.estimate_error)},
         {"rays", f.rays},
         {"steps", f.steps},
         {"lost_rays", f.lost_rays},
         {"degenerate_rays", f.degenerate_rays},
         {"terminated_rays", f.terminated_rays},
         {"message_bytes", optional_json(f.message_bytes)},
         {"raw_bytes", f.raw_bytes},
         {"devices", devices}};
  for (auto it = f.extra.begin(); it != f.extra.end(); ++it) j[it.key()] = it.value();
  return j;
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
    total += f.times.total;
    if (f.load_imbalance) imbalance += *f.load_imbalance, ++imbalance_frames;
    lost += f.lost_rays;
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
