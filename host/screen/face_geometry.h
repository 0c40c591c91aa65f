// host/screen/face_geometry.h — a boundary face on the screen: its triangle
// under a camera's screen vertices, which way it faces, the pixels its box
// covers, and the depth of its plane at a point.
// Owns: the face geometry that the renderer's projection (render/projection.h)
// and the planner's view of the screen (visibility.h, entry_depth.h) share,
// so that both decide facing and depth alike.  Knows meshes and cameras, never
// tiles, backends or costs.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "mesh/mesh.h"

namespace pray {

// Boundary face `code`'s screen triangle under `screen` (x, y, z, s of each
// vertex) into x, y, z, and which way it faces: 1 towards the viewer, 0
// edge-on (twice its signed area, outward order, within a relative 1e-9 of
// zero), -1 away or not finite.
template <class Real>
int screen_face(const TetMesh& mesh, const std::vector<Real>& screen, int32_t code, double* x,
                double* y, double* z);

// The depth at the point (px, py) of the plane through a face's screen
// corners (x, y, z), by the point's barycentric weights in the screen
// triangle; whether the point is inside it (edges included); and whether
// the face is edge-on (no plane: depth and inside are not set).
struct PlaneDepth {
  double depth = 0;
  bool inside = false, edge_on = false;
};
PlaneDepth plane_depth(const double* x, const double* y, const double* z, double px, double py);

// The pixels whose centre (c + 0.5, height - r - 0.5) can lie in the
// triangle: col0, row0, col1, row1 (inclusive) within the image; false when
// none.
bool pixel_box(const double* x, const double* y, int width, int height,
               std::array<int32_t, 4>& box);

}  // namespace pray
