// host/app/info_compare.cpp — `pray info PATH` and `pray compare A B`.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "app/commands.h"
#include "app/stats.h"
#include "io/image.h"
#include "mesh/loaders.h"
#include "mesh/scenes.h"
#include "mesh/series.h"
#include "optics/opacity_unit.h"
#include "render/frame_context.h"
#include "util/timer.h"

namespace pray {

int run_info(const std::string& path, const std::string& field, bool repair, const std::string& tf,
             double density, bool list_fields) {
  FieldRequest request;
  request.name = field;
  request.list_arrays = true;
  // A time series: its files, and the first one's mesh (as render's first frame).
  std::vector<SeriesFile> series;
  if (path.rfind("scene:", 0) != 0 && is_mesh_series(path)) series = list_mesh_series(path);
  RawMesh raw = path.rfind("scene:", 0) == 0 ? make_scene(path)
                : series.empty()             ? load_mesh_file(path, request)
                                             : load_mesh_file(series.front().path, request);
  // Point arrays first, then cell arrays, each in file order (convert.py's order).
  std::vector<ArrayInfo> arrays = std::move(raw.arrays);
  std::stable_partition(arrays.begin(), arrays.end(),
                        [](const ArrayInfo& a) { return a.association == Association::Point; });
  if (list_fields) {
    for (const ArrayInfo& a : arrays) {
      char line[64];
      std::snprintf(line, sizeof line, " %lld %.9g %.9g", static_cast<long long>(a.components),
                    a.min, a.max);
      std::cout << association_name(a.association) << " " << a.name << line << "\n";
    }
    std::cout << std::flush;
    return 0;
  }
  // Lenient: count degenerate and non-manifold cells instead of failing, so
  // that info can report them; structural errors still fail (exit 2).
  check_build_memory(raw);
  const TetMesh mesh = build_mesh(std::move(raw), BuildOptions{repair, !repair});
  nlohmann::json j = mesh_json(mesh);
  if (!tf.empty()) {
    if (!(density >= 0 && density <= 1e6)) throw InputError("--density: must lie in [0, 1e6]");
    FrameSettings settings;
    settings.density = density / default_opacity_unit_distance(mesh);
    const FrameContext ctx = make_frame_context(
        mesh, load_transfer_function(tf, mesh.range_lo, mesh.range_hi), settings);
    const auto t0 = Clock::now();
    const std::optional<TetMesh> visible = visible_submesh(mesh, ctx);
    const TetMesh& walked = visible ? *visible : mesh;
    CullReport cull{true, int64_t(walked.tets.size()), int64_t(walked.external_faces.size()),
                    ms_since(t0)};
    j["culling"] = cull_json(cull, mesh);
    j["culling"]["tf"] = tf;
    j["culling"]["density"] = density;
  }
  if (!series.empty()) {
    nlohmann::json files = nlohmann::json::array();
    for (const SeriesFile& f : series) files.push_back({{"file", f.path}, {"time", f.time}});
    j["series"] = {{"count", series.size()}, {"files", files}, {"mesh_of", series.front().path}};
  }
  j["arrays"] = nlohmann::json::array();
  for (const ArrayInfo& a : arrays) {
    const auto number = [](double v) {
      return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v);
    };
    j["arrays"].push_back({{"association", association_name(a.association)},
                           {"name", a.name},
                           {"components", a.components},
                           {"numeric", a.numeric},
                           {"range", {number(a.min), number(a.max)}}});
  }
  std::cout << json_text(j, 2) << std::endl;
  return 0;
}

// An image that cannot be read is bad input (exit 2, docs/cli.md).
Image read_input_image(const std::string& path) {
  try {
    return read_image(path);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
}

// The per-channel |A - B| of two images; for 8-bit files the colour scaled so
// that the largest difference is white (all black when they are equal).
Image difference_image(const Image& a, const Image& b, const std::string& path) {
  Image d(a.width, a.height);
  double top = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) {
    d.rgba[i] = std::fabs(a.rgba[i] - b.rgba[i]);
    top = std::max(top, double(d.rgba[i]));
  }
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".exr") return d;
  for (size_t i = 0; i < d.rgba.size(); i += 4) {
    const float alpha = d.rgba[i + 3];
    for (size_t c = 0; c < 3; ++c)
      d.rgba[i + c] = top > 0 ? float(std::max(d.rgba[i + c], alpha) / top) : 0.0f;
    d.rgba[i + 3] = 1;
  }
  return d;
}

int run_compare(const std::string& a, const std::string& b, const CompareOptions& options) {
  if (!options.diff.empty()) {
    try {
      check_image_path(options.diff);
    } catch (const std::runtime_error& e) {
      throw InputError("--diff " + options.diff + ": " + e.what());
    }
  }
  const Image ia = read_input_image(a), ib = read_input_image(b);
  if (ia.width != ib.width || ia.height != ib.height)
    throw InputError("compare: size mismatch: " + std::to_string(ia.width) + "x" +
                     std::to_string(ia.height) + " vs " + std::to_string(ib.width) + "x" +
                     std::to_string(ib.height));
  const ImageDiff d = compare_images(ia, ib);
  const bool within = (options.max_rmse < 0 || d.rmse <= options.max_rmse) &&
                      (options.max_abs < 0 || d.max_abs <= options.max_abs);
  // PSNR is infinite for equal images: JSON null (JSON has no infinity).
  nlohmann::json j{{"rmse", d.rmse},
                   {"max_abs", d.max_abs},
                   {"psnr", std::isfinite(d.psnr) ? nlohmann::json(d.psnr) : nlohmann::json()},
                   {"pixels_differing", d.pixels_differing},
                   {"width", ia.width},
                   {"height", ia.height}};
  if (options.max_rmse >= 0 || options.max_abs >= 0) {
    const auto limit = [](double v) { return v >= 0 ? nlohmann::json(v) : nlohmann::json(); };
    j["thresholds"] = {{"max_rmse", limit(options.max_rmse)}, {"max_abs", limit(options.max_abs)}};
    j["within"] = within;
  }
  if (!options.diff.empty()) {
    try {
      write_image(options.diff, difference_image(ia, ib, options.diff));
    } catch (const std::runtime_error& e) {
      throw std::runtime_error("--diff " + options.diff + ": " + e.what());
    }
    j["diff"] = options.diff;
  }
  std::cout << j.dump(2) << std::endl;
  return within ? 0 : kExitFailure;
}

}  // namespace pray
