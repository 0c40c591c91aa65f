// host/app/series_source.h — the meshes of a time series for `pray render
// --mesh run.pvd` or `--mesh 'run_%04d.vtu'`: one frame per file, in order.
//
// Owns: the transfer function's range over the whole series (--range, or
// the union of every file's field range, found by reading the files once
// before the first frame), and each frame's mesh: built from its file, or,
// when the file has the previous file's vertices and cells, the previous
// mesh with only the new scalars (replace_scalars: no second build, and
// the planner's costs still fit).  The frame loop (render_command.cpp)
// asks for frame f's mesh before its camera.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app/render_options.h"
#include "mesh/mesh.h"
#include "mesh/series.h"

namespace pray {

class SeriesSource {
 public:
  // Lists the files and fixes the range (reading every file once unless
  // options.has_range).  Throws InputError.
  explicit SeriesSource(const RenderOptions& options);

  size_t size() const { return files_.size(); }
  const SeriesFile& file(size_t i) const { return files_[i]; }
  // The build options every frame's mesh is built with (the series' range).
  const BuildOptions& build_options() const { return build_; }

  // File i into mesh.  True when the mesh was built anew (other vertices
  // or cells than the previous file's: contexts that depend on the
  // geometry need making again), false when only its scalars changed.
  bool load(size_t i, TetMesh& mesh);

 private:
  RawMesh read(size_t i, bool quiet) const;
  // File i's scalar against the first file read: the same field (name and
  // point or cell data), or InputError saying to give --field.
  void check_field(size_t i, const RawMesh& raw);

  RenderOptions options_;
  std::vector<SeriesFile> files_;
  BuildOptions build_;
  // What the current mesh was built from, to tell whether the next file
  // has the same vertices and cells.
  std::vector<float> xyz_;
  std::vector<int32_t> tets_;
  BuildMap map_;
  bool loaded_ = false;
  std::optional<std::pair<std::string, std::string>> first_field_;  // its file, its field
};

}  // namespace pray
