#include "mesh/clip.h"

#include <unordered_map>

#include "mesh/vtk_cells.h"

namespace pray {

TetMesh clip_mesh(const TetMesh& mesh, const std::array<double, 3>& n, double offset) {
  const size_t nv = mesh.vertices.size();
  std::vector<double> h(nv);  // signed distance (times |n|) to the plane
  for (size_t i = 0; i < nv; ++i) {
    const Vertex& v = mesh.vertices[i];
    h[i] = n[0] * v.x + n[1] * v.y + n[2] * v.z - offset;
  }
  const bool cells = !mesh.tet_scalar.empty();
  RawMesh raw;
  raw.source = mesh.source + " (clipped)";
  raw.field = mesh.field;
  std::vector<int32_t> id(nv, -1);  // mesh vertex -> raw vertex, for vertices kept
  auto keep = [&](int32_t v) {
    if (id[size_t(v)] < 0) {
      const Vertex& p = mesh.vertices[size_t(v)];
      id[size_t(v)] = int32_t(raw.vertex_count());
      raw.add_vertex(p.x, p.y, p.z, p.s);
    }
    return id[size_t(v)];
  };
  // The vertex where the plane cuts edge (a, b), a on the positive side:
  // computed from the edge in one order (smaller id first), once, so every
  // tet around the edge gets the same vertex.
  std::unordered_map<uint64_t, int32_t> cut;
  auto cut_vertex = [&](int32_t a, int32_t b) {
    const int32_t lo = std::min(a, b), hi = std::max(a, b);
    const uint64_t key = (uint64_t(uint32_t(lo)) << 32) | uint32_t(hi);
    const auto found = cut.find(key);
    if (found != cut.end()) return found->second;
    const Vertex& p = mesh.vertices[size_t(lo)];
    const Vertex& q = mesh.vertices[size_t(hi)];
    const double t = h[size_t(lo)] / (h[size_t(lo)] - h[size_t(hi)]);  // h changes sign
    auto mix = [t](float x, float y) { return float(double(x) + t * (double(y) - double(x))); };
    const int32_t v = int32_t(raw.vertex_count());
    raw.add_vertex(mix(p.x, q.x), mix(p.y, q.y), mix(p.z, q.z), mix(p.s, q.s));
    cut.emplace(key, v);
    return v;
  };
  CellSplitter split(raw);
  const VtkCellType& tetra = *find_vtk_cell_type(10);
  const VtkCellType& wedge = *find_vtk_cell_type(13);
  std::vector<int64_t> parent;  // the mesh tet of each cell added
  for (size_t t = 0; t < mesh.tets.size(); ++t) {
    const PrayTet& tet = mesh.tets[t];
    int in[4], out[4], ni = 0, no = 0;
    for (int k = 0; k < 4; ++k) (h[size_t(tet.v[k])] > 0 ? in[ni++] : out[no++]) = tet.v[k];
    const int64_t cell = int64_t(parent.size());
    if (ni == 0) continue;
    if (ni == 4) {
      const int32_t ids[4] = {keep(tet.v[0]), keep(tet.v[1]), keep(tet.v[2]), keep(tet.v[3])};
      split.add(tetra, ids, 4, cell, -1);
    } else if (ni == 1) {  // a tet: the vertex and the cuts of its three edges
      const int32_t ids[4] = {keep(in[0]), cut_vertex(in[0], out[0]), cut_vertex(in[0], out[1]),
                              cut_vertex(in[0], out[2])};
      split.add(tetra, ids, 4, cell, -1);
    } else if (ni == 3) {  // a wedge: the face kept and the cuts of the edges to the fourth
      const int32_t ids[6] = {keep(in[0]),
                              keep(in[1]),
                              keep(in[2]),
                              cut_vertex(in[0], out[0]),
                              cut_vertex(in[1], out[0]),
                              cut_vertex(in[2], out[0])};
      split.add(wedge, ids, 6, cell, -1);
    } else {  // two on each side: a wedge between the triangles at the two kept vertices
      const int32_t ids[6] = {keep(in[0]), cut_vertex(in[0], out[0]), cut_vertex(in[0], out[1]),
                              keep(in[1]), cut_vertex(in[1], out[0]), cut_vertex(in[1], out[1])};
      split.add(wedge, ids, 6, cell, -1);
    }
    parent.push_back(int64_t(t));
  }
  if (raw.tets.empty()) {
    TetMesh empty;
    empty.id = next_mesh_id();
    empty.source = raw.source;
    empty.field = mesh.field;
    empty.bounds = mesh.bounds;
    empty.radius = mesh.radius;
    empty.scalar_min = mesh.scalar_min, empty.scalar_max = mesh.scalar_max;
    return empty;
  }
  if (cells) {
    raw.scalar.clear();
    raw.cell_scalar.reserve(raw.tet_count());
    for (const int64_t c : split.tet_cell())
      raw.cell_scalar.push_back(mesh.tet_scalar[size_t(parent[size_t(c)])]);
  }
  BuildOptions build;
  build.lenient = true;    // slivers at the cut are walked, not refused
  build.has_range = true;  // the scalars are normalised already: [0, 1] stays [0, 1]
  build.range_lo = 0, build.range_hi = 1;
  TetMesh part = build_mesh(std::move(raw), build);
  // the whole mesh's frame of reference (the camera was fitted to it)
  part.bounds = mesh.bounds;
  part.radius = mesh.radius;
  part.scalar_min = mesh.scalar_min, part.scalar_max = mesh.scalar_max;
  return part;
}

}  // namespace pray
