#include "mesh/clip.h"

#include <algorithm>
#include <unordered_map>
#include <vector>

#include "mesh/vtk_cells.h"

namespace pray {

namespace {

// The positive part of a mesh as a raw mesh, built a tet at a time.
class PlaneCut {
 public:
  PlaneCut(const TetMesh& mesh, const std::array<double, 3>& n, double offset)
      : mesh_(mesh), h_(mesh.vertices.size()), id_(mesh.vertices.size(), -1), split_(raw_) {
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
      const Vertex& v = mesh.vertices[i];
      h_[i] = n[0] * v.x + n[1] * v.y + n[2] * v.z - offset;
    }
    raw_.source = mesh.source + " (clipped)";
    raw_.field = mesh.field;
  }

  // Tet t's part on the positive side: none, the tet, a tet (one vertex
  // in) or a wedge (three in, or two on each side).
  void add(size_t t) {
    const PrayTet& tet = mesh_.tets[t];
    int in[4], out[4], ni = 0, no = 0;
    for (int k = 0; k < 4; ++k) (h_[size_t(tet.v[k])] > 0 ? in[ni++] : out[no++]) = tet.v[k];
    const int64_t cell = int64_t(parent_.size());
    if (ni == 0) return;
    if (ni == 4) {
      const int32_t ids[4] = {keep(tet.v[0]), keep(tet.v[1]), keep(tet.v[2]), keep(tet.v[3])};
      split_.add(tetra_, ids, 4, cell, -1);
    } else if (ni == 1) {  // a tet: the vertex and the cuts of its three edges
      const int32_t ids[4] = {keep(in[0]), cut_vertex(in[0], out[0]), cut_vertex(in[0], out[1]),
                              cut_vertex(in[0], out[2])};
      split_.add(tetra_, ids, 4, cell, -1);
    } else if (ni == 3) {  // a wedge: the face kept and the cuts of the edges to the fourth
      const int32_t ids[6] = {keep(in[0]),
                              keep(in[1]),
                              keep(in[2]),
                              cut_vertex(in[0], out[0]),
                              cut_vertex(in[1], out[0]),
                              cut_vertex(in[2], out[0])};
      split_.add(wedge_, ids, 6, cell, -1);
    } else {  // two on each side: a wedge between the triangles at the two kept vertices
      const int32_t ids[6] = {keep(in[0]), cut_vertex(in[0], out[0]), cut_vertex(in[0], out[1]),
                              keep(in[1]), cut_vertex(in[1], out[0]), cut_vertex(in[1], out[1])};
      split_.add(wedge_, ids, 6, cell, -1);
    }
    parent_.push_back(int64_t(t));
  }

  // The raw mesh of every part added; cell data follows each part's tet.
  RawMesh take() {
    if (!mesh_.tet_scalar.empty() && !raw_.tets.empty()) {
      raw_.scalar.clear();
      raw_.cell_scalar.reserve(raw_.tet_count());
      for (const int64_t c : split_.tet_cell())
        raw_.cell_scalar.push_back(mesh_.tet_scalar[size_t(parent_[size_t(c)])]);
    }
    return std::move(raw_);
  }

 private:
  // Vertex v of the mesh in the part (added the first time).
  int32_t keep(int32_t v) {
    if (id_[size_t(v)] < 0) {
      const Vertex& p = mesh_.vertices[size_t(v)];
      id_[size_t(v)] = int32_t(raw_.vertex_count());
      raw_.add_vertex(p.x, p.y, p.z, p.s);
    }
    return id_[size_t(v)];
  }

  // The vertex where the plane cuts edge (a, b), a on the positive side:
  // computed from the edge in one order (smaller id first), once, so every
  // tet around the edge gets the same vertex.
  int32_t cut_vertex(int32_t a, int32_t b) {
    const int32_t lo = std::min(a, b), hi = std::max(a, b);
    const uint64_t key = (uint64_t(uint32_t(lo)) << 32) | uint32_t(hi);
    const auto found = cut_.find(key);
    if (found != cut_.end()) return found->second;
    const Vertex& p = mesh_.vertices[size_t(lo)];
    const Vertex& q = mesh_.vertices[size_t(hi)];
    const double t = h_[size_t(lo)] / (h_[size_t(lo)] - h_[size_t(hi)]);  // h changes sign
    auto mix = [t](float x, float y) { return float(double(x) + t * (double(y) - double(x))); };
    const int32_t v = int32_t(raw_.vertex_count());
    raw_.add_vertex(mix(p.x, q.x), mix(p.y, q.y), mix(p.z, q.z), mix(p.s, q.s));
    cut_.emplace(key, v);
    return v;
  }

  const TetMesh& mesh_;
  std::vector<double> h_;    // signed distance (times |n|) to the plane
  std::vector<int32_t> id_;  // mesh vertex -> raw vertex, for vertices kept
  std::unordered_map<uint64_t, int32_t> cut_;
  RawMesh raw_;
  CellSplitter split_;           // into raw_
  std::vector<int64_t> parent_;  // the mesh tet of each cell added
  const VtkCellType& tetra_ = *find_vtk_cell_type(10);
  const VtkCellType& wedge_ = *find_vtk_cell_type(13);
};

// The whole mesh's frame of reference on the part (the camera was fitted to
// it): bounds, radius, scalar range.
void keep_frame(const TetMesh& whole, TetMesh& part) {
  part.bounds = whole.bounds;
  part.radius = whole.radius;
  part.scalar_min = whole.scalar_min, part.scalar_max = whole.scalar_max;
}

}  // namespace

TetMesh clip_mesh(const TetMesh& mesh, const std::array<double, 3>& n, double offset) {
  PlaneCut cut(mesh, n, offset);
  for (size_t t = 0; t < mesh.tets.size(); ++t) cut.add(t);
  RawMesh raw = cut.take();
  if (raw.tets.empty()) {
    TetMesh empty;
    empty.id = next_mesh_id();
    empty.source = raw.source;
    empty.field = mesh.field;
    keep_frame(mesh, empty);
    return empty;
  }
  BuildOptions build;
  build.lenient = true;    // slivers at the cut are walked, not refused
  build.has_range = true;  // the scalars are normalised already: [0, 1] stays [0, 1]
  build.range_lo = 0, build.range_hi = 1;
  TetMesh part = build_mesh(std::move(raw), build);
  keep_frame(mesh, part);
  return part;
}

}  // namespace pray
