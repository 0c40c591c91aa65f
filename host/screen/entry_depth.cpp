#include "screen/entry_depth.h"

#include <limits>

#include "screen/face_geometry.h"

namespace pray {

EntryDepths::EntryDepths(const TetMesh& mesh, const Camera& camera) : mesh_(mesh), camera_(camera) {
  screen_vertices(mesh, camera, screen_);
}

float EntryDepths::at(int32_t code, int col, int row) const {
  if (code < 0 || size_t(code >> 2) >= mesh_.tets.size())
    return std::numeric_limits<float>::quiet_NaN();
  double x[3], y[3], z[3];
  screen_face(mesh_, screen_, code, x, y, z);
  const PlaneDepth d = plane_depth(x, y, z, camera_.pixel_x(col), camera_.pixel_y(row));
  return float(d.edge_on ? (z[0] + z[1] + z[2]) / 3 : d.depth);
}

}  // namespace pray
