// host/mesh/loaders.cpp — picks the loader by file extension.
#include "mesh/loaders.h"

#include <filesystem>
#include <system_error>

#include "mesh/series.h"
#include "util/log.h"
#include "util/memory.h"
#include "util/text_reader.h"

namespace pray {
RawMesh load_mesh_file(const std::string& path, const std::string& field) {
  FieldRequest request;
  request.name = field;
  return load_mesh_file(path, request);
}

RawMesh load_mesh_file(const std::string& path, const FieldRequest& field) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (!ec) check_parse_memory(path, "loading it", estimate_load_memory(bytes));
  const std::string ext = text::lower_extension(path);
  if (ext == ".vtk") return load_vtk(path, field);
  if (ext == ".vtu") return load_vtu(path, field);
  if (ext == ".pvtu") return load_pvtu(path, field);
  if (ext != ".off" && ext != ".node" && ext != ".ele")
    throw InputError(path + ": unknown mesh format '" + ext +
                     "' (pray reads .off, .vtk, .vtu, .pvtu and TetGen .node/.ele; convert "
                     "others with tools/convert.py)");
  // These formats carry at most one scalar, so there is nothing to select.
  if (!field.name.empty())
    log_warning(path + ": --field " + field.name +
                " ignored: only .vtk and .vtu files have named fields");
  RawMesh raw = ext == ".off" ? load_off(path) : load_tetgen(path);
  if (raw.field.empty() && !field.quiet)
    log_info(path + ": no scalar (" +
             (ext == ".off" ? "vertices have no 4th column" : "the nodes have no attribute") +
             "): rendering the geometry with a constant scalar (the middle of the transfer "
             "function)");
  return raw;
}

std::vector<std::string> mesh_input_files(const std::string& path) {
  std::vector<std::string> files;
  // What cannot be read names no more files: nothing there to overwrite,
  // and loading reports it (in a cluster, ranks without the file are sent
  // the mesh).
  const auto listed = [](auto&& list) {
    try {
      return list();
    } catch (const InputError&) {
      return decltype(list()){};
    }
  };
  const auto add_mesh = [&](const std::string& file) {
    const std::string ext = text::lower_extension(file);
    if (ext == ".node" || ext == ".ele") {
      for (const std::string& f : tetgen_files(file)) files.push_back(f);
      return;
    }
    files.push_back(file);
    if (ext == ".pvtu")
      for (const std::string& piece : listed([&] { return pvtu_piece_files(file); }))
        files.push_back(piece);
  };
  if (is_mesh_series(path)) {  // a pattern's syntax is checked here, not tolerated
    if (text::lower_extension(path) == ".pvd") files.push_back(path);
    for (const SeriesFile& member : listed([&] { return list_mesh_series(path); }))
      add_mesh(member.path);
  } else {
    add_mesh(path);
  }
  return files;
}

void check_parse_memory(const std::string& path, const std::string& what, uint64_t bytes) {
  check_memory(path, what, bytes, available_memory());
}

uint64_t estimate_load_memory(uint64_t file_bytes) {
  // Every format parses into at least half its size (binary VTK with double
  // coordinates: 24 file bytes -> 12 for a point), on top of the bytes.
  return saturating_add(file_bytes, file_bytes / 2);
}

}  // namespace pray
