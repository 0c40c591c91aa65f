// host/view/camera.h — rotation (eq. 3.1-3.4), orthographic projection and
// image fitting.
// Owns: the map from world points to screen space: x, y in pixels (y up,
// pixel (col, row) has its centre at (col + 0.5, height - row - 0.5)) and z
// the depth in world units (larger = nearer; rays travel towards -z).  Fitting
// scales pixels, never world lengths along the ray.  Must not know about
// tiles, faces or backends.
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "mesh/mesh.h"

namespace pray {

struct ViewAngles {
  double rx = 0, ry = 0, rz = 0;  // degrees
};

struct Camera {
  ViewAngles angles;
  glm::dmat3 rotation{1.0};           // P_new = P . Rx . Ry . Rz, P a row vector (eq. 3.4)
  glm::dvec3 center{0.0};             // world point that lands on the image centre
  double scale = 1;                   // pixels per world unit
  double origin_x = 0, origin_y = 0;  // screen position of `center`
  int width = 0, height = 0;

  // Screen-space position of a world point.
  glm::dvec3 to_screen(const glm::dvec3& p) const {
    const glm::dvec3 r = (p - center) * rotation;  // row vector times matrix
    return {origin_x + scale * r.x, origin_y + scale * r.y, r.z};
  }
  // The world point at screen position (x, y) and depth z: to_screen's inverse.
  glm::dvec3 from_screen(double x, double y, double z) const {
    const glm::dvec3 r{(x - origin_x) / scale, (y - origin_y) / scale, z};
    return center + rotation * r;  // rotation is orthonormal: (v * R) * R^T = v
  }
  // Centre of pixel (col, row) in screen space.
  double pixel_x(int col) const { return col + 0.5; }
  double pixel_y(int row) const { return height - row - 0.5; }
};

// Rx(b) . Ry(c) . Rz(d) of eqs. (3.1)-(3.3), angles in degrees, as a matrix
// acting on row vectors.
glm::dmat3 rotation_matrix(const ViewAngles& angles);

// Fits the mesh's bounding sphere (bounds centre, radius) into the image with
// a small margin, so the fit does not change as the view rotates.  The scale
// is rounded down to 4 significant bits and the centre lands on a pixel
// centre: at axis-aligned views, dyadic grids (cube:N) put vertices exactly on
// pixel centres, the hard case for traversal.
Camera fit_camera(const TetMesh& mesh, const ViewAngles& angles, int width, int height);

// Screen-space vertices for the kernels: 4 reals per vertex (x, y, z, s).
void screen_vertices(const TetMesh& mesh, const Camera& camera, std::vector<float>& out);
void screen_vertices(const TetMesh& mesh, const Camera& camera, std::vector<double>& out);

}  // namespace pray
