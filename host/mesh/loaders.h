// host/mesh/loaders.h — mesh files into RawMesh (docs/cli.md, input formats).
// Owns: parsing of .off, VTK legacy .vtk (UNSTRUCTURED_GRID, ASCII and BINARY,
// layouts 4.2 and 5.1), VTK XML .vtu / .pvtu (every layout VTK writes) and
// TetGen .node/.ele.  Parsing only: structural
// checks (truncation, counts, syntax, index range, non-finite numbers) throw
// InputError naming the file and line/record; geometric validation is
// build_mesh()'s (mesh.h).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "mesh/mesh.h"

namespace pray {

// By extension: .off, .vtk, .vtu, .pvtu, .node or .ele (the other of the
// pair is found next to it).  `field` selects a VTK point- or cell-data array
// by name ("" = the rules of field.h).
RawMesh load_mesh_file(const std::string& path, const FieldRequest& field);
RawMesh load_mesh_file(const std::string& path, const std::string& field = "");

RawMesh load_off(const std::string& path);
RawMesh load_vtk(const std::string& path, const std::string& field = "");
RawMesh load_vtk(const std::string& path, const FieldRequest& field);
RawMesh load_vtu(const std::string& path, const FieldRequest& field = {});
RawMesh load_pvtu(const std::string& path, const FieldRequest& field = {});
RawMesh load_tetgen(const std::string& path);  // path to .node or .ele

// The .node and the .ele file of the TetGen pair `path` names (either).
std::array<std::string, 2> tetgen_files(const std::string& path);
// The piece files a .pvtu names (reads it; throws InputError).
std::vector<std::string> pvtu_piece_files(const std::string& path);

// Every file that loading `path` (with --mesh) reads: the file; both files
// of a TetGen pair; a .pvtu and each of its pieces; a series (a .pvd or a
// printf pattern, mesh/series.h): its .pvd and each member's files.  No
// output may name one of them (app/outputs.h).  Reads what it must to know
// (a .pvtu, a .pvd, a pattern's folder); one it cannot read adds no names
// (loading reports it).  Throws InputError for a bad pattern ('%99..9d').
std::vector<std::string> mesh_input_files(const std::string& path);

// A .pvtu read by several processes (cluster mode, docs/cluster.md): each
// reads the piece files whose index modulo `ranks` is `rank` into bytes
// (read_pvtu_share), the shares go to every process, and each assembles
// from all of them, in any order, the mesh load_pvtu reads
// (assemble_pvtu_shares: the same points, cells and scalar, bit for bit).
// Throws InputError on bad input, std::runtime_error on malformed shares.
std::vector<uint8_t> read_pvtu_share(const std::string& path, const FieldRequest& field, int rank,
                                     int ranks);
RawMesh assemble_pvtu_shares(const std::string& path,
                             const std::vector<std::vector<uint8_t>>& shares,
                             const FieldRequest& field = {});

// The same parsers over bytes already in memory (the loaders above read the
// whole file first, then call these); the paths only name the input in
// messages.  For fuzzing and tests.
RawMesh parse_off(const std::string& path, std::string_view bytes);
RawMesh parse_vtk(const std::string& path, std::string_view bytes, const std::string& field = "");
RawMesh parse_vtk(const std::string& path, std::string_view bytes, const FieldRequest& field);
RawMesh parse_vtu(const std::string& path, std::string_view bytes, const FieldRequest& field = {});
RawMesh parse_tetgen(const std::string& node_path, std::string_view node_bytes,
                     const std::string& ele_path, std::string_view ele_bytes);

// Peak while loading a mesh file of `file_bytes` and building it: the file
// in memory plus a lower bound of what its records parse into (so that the
// check refuses only files that cannot fit; util/memory.h).  load_mesh_file
// checks it before reading; the parsers check their larger steps
// (check_parse_memory) once the counts are known.
uint64_t estimate_load_memory(uint64_t file_bytes);

// Refuses, with InputError "<path>: <what> needs N, M available (source)",
// a step of a parse that would allocate more than this process may:
// `bytes` is what the parse holds and is about to allocate (ASCII VTK
// hexahedra grow about 9x their text: 18 bytes of file become 6 tetrahedra).
void check_parse_memory(const std::string& path, const std::string& what, uint64_t bytes);

}  // namespace pray
