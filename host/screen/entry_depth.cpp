#include "screen/entry_depth.h"

#include <limits>

#include "screen/face_geometry.h"

namespace pray {

EntryDepths::EntryDepths(const TetMesh& mesh, const Camera& camera) : mesh_(mesh), camera_(camera) {
  screen_vertices(mesh, camera, screen_);
}

float EntryDepths::at(int32_t code, int col, int row) const {
  Face face;
  return at(code, col, row, face);
}

float EntryDepths::at(int32_t code, int col, int row, Face& last) const {
  if (code < 0 || size_t(code >> 2) >= mesh_.tets.size())
    return std::numeric_limits<float>::quiet_NaN();
  if (code != last.code) {
    screen_face(mesh_, screen_, code, last.x, last.y, last.z);
    last.code = code;
  }
  const double* x = last.x;
  const double* y = last.y;
  const double* z = last.z;
  const PlaneDepth d = plane_depth(x, y, z, camera_.pixel_x(col), camera_.pixel_y(row));
  return float(d.edge_on ? (z[0] + z[1] + z[2]) / 3 : d.depth);
}

}  // namespace pray
