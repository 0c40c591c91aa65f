// host/mesh/loaders.cpp — picks the loader by file extension.
#include "mesh/loaders.h"

#include "mesh/text_reader.h"
#include "util/log.h"

namespace pray {
RawMesh load_mesh_file(const std::string& path, const std::string& field) {
  const std::string ext = mesh_text::lower_extension(path);
  if (ext == ".vtk") return load_vtk(path, field);
  if (ext != ".off" && ext != ".node" && ext != ".ele")
    throw InputError(path + ": unknown mesh format '" + ext +
                     "' (pray reads .off, .vtk and TetGen .node/.ele; convert others with "
                     "tools/convert.py)");
  // These formats carry at most one scalar, so there is nothing to select.
  if (!field.empty())
    log_warning(path + ": --field " + field + " ignored: only .vtk files have named fields");
  if (ext == ".off") return load_off(path);
  return load_tetgen(path);
}

}  // namespace pray
