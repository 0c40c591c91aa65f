#include "mesh/submesh.h"

#include <stdexcept>

namespace pray {

TetMesh submesh(const TetMesh& mesh, const std::vector<uint8_t>& keep) {
  if (keep.size() != mesh.tets.size()) throw std::logic_error("submesh: one flag per tet");
  TetMesh out;
  out.id = next_mesh_id();
  out.source = mesh.source;
  out.field = mesh.field;
  out.vertices = mesh.vertices;
  out.bounds = mesh.bounds;
  out.radius = mesh.radius;
  out.scalar_min = mesh.scalar_min;
  out.scalar_max = mesh.scalar_max;
  out.report = mesh.report;
  std::vector<int32_t> index(mesh.tets.size(), -1);  // new index of each kept tet
  int32_t kept = 0;
  for (size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) index[i] = kept++;
  out.tets.reserve(size_t(kept));
  for (size_t i = 0; i < mesh.tets.size(); ++i) {
    if (!keep[i]) continue;
    PrayTet t = mesh.tets[i];
    for (int f = 0; f < 4; ++f) {
      const int32_t n = t.n[f];
      // across face f: (neighbour << 2) | its local face, or -1
      t.n[f] = n >= 0 && index[size_t(n >> 2)] >= 0 ? (index[size_t(n >> 2)] << 2) | (n & 3) : -1;
      if (t.n[f] < 0) out.external_faces.push_back((int32_t(out.tets.size()) << 2) | f);
    }
    out.tets.push_back(t);
    if (!mesh.tet_scalar.empty()) out.tet_scalar.push_back(mesh.tet_scalar[i]);  // cell data
  }
  return out;
}

}  // namespace pray
