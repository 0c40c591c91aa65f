// host/mesh/mesh.h — the tetrahedral mesh: raw input as loaded, and the
// render-ready form (flat arrays, face adjacency, boundary faces).
//
// Owns: RawMesh (what a loader or scene generator produces), TetMesh (what
// renderers read), validation and repair, the hexahedron split, adjacency by
// face hashing.  Must not know about views, images or backends.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "mesh/field.h"
#include "shared/types.h"
#include "util/error.h"

namespace pray {

// What a loader produces, before validation.  Coordinates and scalars as read.
struct RawMesh {
  std::string source;               // file path or scene name, for messages
  std::vector<float> xyz;           // 3 per vertex
  std::vector<float> scalar;        // 1 per vertex, or empty (then all 0)
  std::string field;                // name of the scalar field, "" if none
  std::vector<int32_t> tets;        // 4 vertex ids per tetrahedron
  std::vector<int64_t> tet_record;  // optional: source record (line) of each tet
  // Cell data: the scalar of each tet (its source cell's value), constant
  // on it; `scalar` is then empty.  Empty for point data.
  std::vector<float> cell_scalar;
  std::vector<ArrayInfo> arrays;  // the file's data arrays (FieldRequest::list_arrays)
  // Vertices and cells already numbered in space-filling order (the built-in
  // scenes' structured grids): build_mesh keeps the numbering.
  bool spatially_ordered = false;
  // The first tetrahedron of each hexahedron whose split overlapped itself
  // (add_hexahedron: a twisted cell, its six tetrahedra not all of one
  // orientation); build_mesh refuses them or, with --repair, drops them.
  std::vector<int64_t> twisted_hexahedra;

  size_t vertex_count() const { return xyz.size() / 3; }
  size_t tet_count() const { return tets.size() / 4; }
  void add_vertex(float x, float y, float z, float s) {
    xyz.insert(xyz.end(), {x, y, z});
    scalar.push_back(s);
  }
  // Appends a hexahedron (VTK_HEXAHEDRON vertex order) as 6 tetrahedra.  The
  // split depends only on global vertex ids (each quad face is cut along the
  // diagonal through its smallest id, the cell is coned from its smallest
  // id), so neighbouring hexahedra always share their triangular faces.
  void add_hexahedron(const std::array<int32_t, 8>& v, int64_t record = -1);
};

// Render-ready vertex: world position and scalar normalised to [0, 1] over
// the field's range.
struct Vertex {
  float x, y, z, s;
};

struct Bounds {
  std::array<double, 3> lo{0, 0, 0}, hi{0, 0, 0};
  std::array<double, 3> center() const {
    return {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2};
  }
};

// What validation found and what it changed.
struct MeshReport {
  int64_t reoriented_tets = 0;      // negatively oriented in the input, flipped
  int64_t degenerate_tets = 0;      // zero volume (or repeated vertex)
  int64_t non_manifold_faces = 0;   // faces shared by more than two tets
  int64_t folded_tets = 0;          // on the same side of a face shared with a neighbour
  int64_t twisted_hexahedra = 0;    // hexahedra whose split tetrahedra overlap
  int64_t coincident_vertices = 0;  // at the position of a vertex with a smaller id
  int64_t coincident_faces = 0;     // boundary faces lying on another one (a crack)
  int64_t merged_vertices = 0;      // coincident vertices merged by --repair
  int64_t dropped_tets = 0;         // removed by --repair
};

struct TetMesh {
  uint64_t id = 0;  // unique per build_mesh() call: lets backends cache uploads safely
  std::string source;
  std::string field;
  std::vector<Vertex> vertices;
  std::vector<PrayTet> tets;            // 32 bytes each
  std::vector<int32_t> external_faces;  // (tet << 2) | local face
  Bounds bounds;
  double radius = 0;  // max distance of a vertex from bounds.center()
  double scalar_min = 0, scalar_max = 0;
  // The values s = 0 and s = 1 stand for: --range, else the field's range;
  // a constant field (or none) lies at s = 0.5, in [value - 0.5, value + 0.5].
  double range_lo = -0.5, range_hi = 0.5;
  // Cell data: the normalised scalar of each tet, constant on it (the
  // vertices' s are then 0); empty for point data.
  std::vector<float> tet_scalar;
  MeshReport report;

  // Host memory of the render-ready arrays.
  size_t bytes() const {
    return vertices.size() * sizeof(Vertex) + tets.size() * sizeof(PrayTet) +
           external_faces.size() * sizeof(int32_t) + tet_scalar.size() * sizeof(float);
  }
  double bytes_per_tet() const {
    return tets.empty() ? 0.0 : double(bytes()) / double(tets.size());
  }
};

struct BuildOptions {
  // Merge coincident vertices (ParaView's Clean to Grid), drop degenerate,
  // folded and twisted cells and detach extra tets at non-manifold faces,
  // with a warning, instead of failing.
  bool repair = false;
  // Count problems instead of failing (pray info).
  bool lenient = false;
  // --range LO,HI: the scalar is normalised over [lo, hi] instead of its own
  // range (values outside fall beyond [0, 1], where the transfer function
  // holds its end values).
  bool has_range = false;
  double range_lo = 0, range_hi = 1;
};

// A fresh TetMesh::id, distinct from every other of this process.
uint64_t next_mesh_id();

// How build_mesh numbered a RawMesh's vertices and tets, so that the next
// file of a time series with the same vertices and cells only brings its
// scalars (replace_scalars).
struct BuildMap {
  std::vector<int32_t> vertex;  // raw vertex i is mesh vertex vertex[i]
  std::vector<size_t> tet;      // mesh tet t is raw tet tet[t]
};

// Validates, reorients, computes adjacency and boundary faces, normalises the
// scalar.  Throws InputError on anything that would render a wrong picture.
// `map`, when given, receives the numbering.
TetMesh build_mesh(RawMesh raw, const BuildOptions& options = {}, BuildMap* map = nullptr);

// The scalar of `raw` (the same vertices and cells as the RawMesh `mesh`
// was built from with `map`) into mesh, normalised as build_mesh does; a
// new mesh id (backends upload it again).  Throws InputError for
// non-finite values or counts that do not match.
void replace_scalars(TetMesh& mesh, const BuildMap& map, const RawMesh& raw,
                     const BuildOptions& options);

// Peak of build_mesh() for a loaded mesh: the raw arrays, the face table and
// the render-ready arrays, alive together (checked before building;
// util/memory.h).
uint64_t estimate_build_memory(int64_t vertices, int64_t tets);
// check_memory of building `raw` (InputError "<source>: building it needs ...").
void check_build_memory(const RawMesh& raw);

// 6 x signed volume of the tetrahedron (a, b, c, d), in double.
double tet_volume6(const float* a, const float* b, const float* c, const float* d);

}  // namespace pray
