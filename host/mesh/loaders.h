// host/mesh/loaders.h — mesh files into RawMesh (SPEC.md, input formats).
// Owns: parsing of .off, VTK legacy .vtk (UNSTRUCTURED_GRID, ASCII and BINARY,
// layouts 4.2 and 5.1) and TetGen .node/.ele.  Parsing only: structural
// checks (truncation, counts, syntax, index range, non-finite numbers) throw
// InputError naming the file and line/record; geometric validation is
// build_mesh()'s (mesh.h).
#pragma once

#include <string>

#include "mesh/mesh.h"

namespace pray {

// By extension: .off, .vtk, .node or .ele (the other of the pair is found
// next to it).  `field` selects a VTK point-data array by name ("" = first).
RawMesh load_mesh_file(const std::string& path, const std::string& field = "");

RawMesh load_off(const std::string& path);
RawMesh load_vtk(const std::string& path, const std::string& field = "");
RawMesh load_tetgen(const std::string& path);  // path to .node or .ele

}  // namespace pray
