#include "app/series_source.h"

#include <algorithm>
#include <filesystem>
#include <limits>

#include "mesh/loaders.h"
#include "util/log.h"
#include "util/memory.h"
#include "util/text_reader.h"

namespace pray {

SeriesSource::SeriesSource(const RenderOptions& options)
    : options_(options), files_(list_mesh_series(options.mesh_path)) {
  build_.repair = options.repair;
  if (options.has_range) {
    build_.has_range = true;
    build_.range_lo = options.range_lo, build_.range_hi = options.range_hi;
    return;
  }
  // The union of the files' ranges: the same value is the same colour in
  // every frame.
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (size_t i = 0; i < files_.size(); ++i) {
    const RawMesh raw = read(i, /*quiet=*/true);
    check_field(i, raw);
    const std::vector<float>& v = raw.cell_scalar.empty() ? raw.scalar : raw.cell_scalar;
    if (v.empty()) continue;
    const auto mm = std::minmax_element(v.begin(), v.end());
    lo = std::min(lo, double(*mm.first)), hi = std::max(hi, double(*mm.second));
  }
  if (lo <= hi) {
    build_.has_range = true;
    build_.range_lo = lo, build_.range_hi = hi;
  }
  log_info(options.mesh_path + ": " + std::to_string(files_.size()) + " files" +
           (lo <= hi ? ", scalar range [" + text::format_real(lo) + ", " + text::format_real(hi) +
                           "] over the series (--range sets it)"
                     : ""));
}

RawMesh SeriesSource::read(size_t i, bool quiet) const {
  const std::string& path = files_[i].path;
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (!ec) check_memory(path, "loading it", estimate_load_memory(bytes), available_memory());
  FieldRequest request;
  request.name = options_.field;
  request.cell_to_point = options_.cell_to_point;
  request.quiet = quiet;
  return load_mesh_file(path, request);
}

void SeriesSource::check_field(size_t i, const RawMesh& raw) {
  const bool any = !raw.scalar.empty() || !raw.cell_scalar.empty();
  const std::string field = !raw.field.empty() ? "the field '" + raw.field + "'"
                            : any              ? "an unnamed scalar"
                                               : "no field";
  const std::string shown = field + (raw.cell_scalar.empty() ? "" : " (cell data)");
  if (!first_field_) {
    first_field_ = {files_[i].path, shown};
    return;
  }
  if (shown == first_field_->second) return;
  throw InputError(text::printable(
      options_.mesh_path + ": " + files_[i].path + " shows " + shown + ", " + first_field_->first +
      " " + first_field_->second +
      ": every frame of a series shows one field; give --field NAME (pray info FILE lists the "
      "arrays)"));
}

bool SeriesSource::load(size_t i, TetMesh& mesh) {
  // The loaders' notes (no arrays, cell data used, skipped cells) once, for the first file.
  RawMesh raw = read(i, /*quiet=*/i > 0);
  check_field(i, raw);
  if (loaded_ && raw.xyz == xyz_ && raw.tets == tets_) {
    replace_scalars(mesh, map_, raw, build_);
    return false;
  }
  check_memory(raw.source, "building it",
               estimate_build_memory(int64_t(raw.vertex_count()), int64_t(raw.tet_count())),
               available_memory());
  xyz_ = raw.xyz;
  tets_ = raw.tets;
  mesh = build_mesh(std::move(raw), build_, &map_);
  loaded_ = true;
  return true;
}

}  // namespace pray
