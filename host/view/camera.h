// host/view/camera.h — rotation (eq. 3.1-3.4), orthographic projection and
// image fitting.
// Owns: the map from world points to screen space: x, y in pixels (y up,
// pixel (col, row) has its centre at (col + 0.5, height - row - 0.5)) and z
// the depth in world units (larger = nearer; rays travel towards -z).  Fitting
// scales pixels, never world lengths along the ray.  Must not know about
// tiles, faces or backends.
#pragma once

#include <array>
#include <glm/glm.hpp>
#include <vector>

#include "mesh/mesh.h"

namespace pray {

struct ViewAngles {
  double rx = 0, ry = 0, rz = 0;  // degrees
};

// The screen map of a frame.  Parallel: x = ox + scale X, y = oy + scale Y,
// z = Z, with (X, Y, Z) = (p - center) . rotation the point in the view's
// frame (the viewer at +Z, rays towards -Z).  Perspective (the eye at
// `center`, d = -Z > 0 in front of it): x = ox + scale X / d,
// y = oy + scale Y / d, z = depth_scale / d, the projective map of
// kernels/shared/lens.h (tets stay tets, rays through the eye become lines of
// constant x, y travelling towards smaller z; larger z is nearer in both).
struct Camera {
  ViewAngles angles;
  glm::dmat3 rotation{1.0};  // P_new = P . Rx . Ry . Rz, P a row vector (eq. 3.4); its
                             // columns are the view's right, up and backward axes
  glm::dvec3 center{0.0};    // parallel: the world point on the image centre; perspective: the eye
  double scale = 1;          // parallel: pixels per world unit; perspective: focal length (pixels)
  double origin_x = 0, origin_y = 0;  // screen position of the view axis
  int width = 0, height = 0;
  bool perspective = false;
  double depth_scale = 1;  // perspective: the screen depth is depth_scale / d

  // Screen-space position of a world point (perspective: in front of the eye).
  glm::dvec3 to_screen(const glm::dvec3& p) const {
    const glm::dvec3 r = (p - center) * rotation;  // row vector times matrix
    if (perspective) {
      const double d = -r.z;
      return {origin_x + scale * r.x / d, origin_y + scale * r.y / d, depth_scale / d};
    }
    return {origin_x + scale * r.x, origin_y + scale * r.y, r.z};
  }
  // The world point at screen position (x, y) and depth z: to_screen's inverse.
  glm::dvec3 from_screen(double x, double y, double z) const {
    if (perspective) {
      const double d = depth_scale / z;
      const glm::dvec3 r{(x - origin_x) * d / scale, (y - origin_y) * d / scale, -d};
      return center + rotation * r;
    }
    const glm::dvec3 r{(x - origin_x) / scale, (y - origin_y) / scale, z};
    return center + rotation * r;  // rotation is orthonormal: (v * R) * R^T = v
  }
  // Pixels per world unit: of the image, or (perspective) at the distance
  // depth_scale in front of the eye (the focal point's, for a vtkCamera).
  double pixels_per_unit() const { return perspective ? scale / depth_scale : scale; }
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

// A camera as VTK's vtkCamera holds it (world units, degrees).
struct ViewCamera {
  glm::dvec3 position{0, 0, 1}, focal_point{0, 0, 0}, view_up{0, 1, 0};
  double view_angle = 30;     // vertical full angle of a perspective view
  double parallel_scale = 1;  // half the height of a parallel view
  bool parallel = false;
};

// What the user gave of a camera (options or a .pvcc file); the rest takes
// vtkCamera's defaults and ResetCamera's fit to the mesh (resolve_camera).
struct CameraRequest {
  bool has_position = false, has_focal_point = false, has_view_up = false;
  bool has_view_angle = false, has_parallel_scale = false, has_parallel = false;
  ViewCamera values;  // the fields whose has_* is set
  bool any() const {
    return has_position || has_focal_point || has_view_up || has_view_angle || has_parallel_scale ||
           has_parallel;
  }
};

// The camera of a request, the missing fields as VTK's ResetCamera sets them
// for the mesh's bounds: focal point the bounds' centre, view up +y, the
// position on the view direction (the request's, else vtkCamera's default
// +z side) at radius / sin(view_angle / 2) from the focal point, parallel
// scale the radius, radius half the bounds' diagonal (a portrait
// width x height image fits it across its width).  Parallel when the
// request says so or gives only a parallel scale, else perspective.  Throws
// InputError when position and focal point coincide or view up is parallel
// to the view direction.
ViewCamera resolve_camera(const CameraRequest& request, const TetMesh& mesh, int width, int height);

// The camera turned `degrees` about its view-up axis through the focal point
// (vtkCamera::Azimuth, ParaView's orbit): the position moves, view up stays.
ViewCamera orbit(const ViewCamera& camera, double degrees);

// The screen map of a vtkCamera for a width x height image: the view axis on
// the image centre; vertical full angle view_angle (perspective, depth scale
// the eye's distance to the focal point) or half-height parallel_scale
// (parallel: the image centre on the focal point; the position only gives
// the direction, the whole mesh is in view as after ParaView's reset of the
// clipping range).
Camera view_camera(const ViewCamera& camera, int width, int height);

// The near plane of a perspective camera whose eye is inside or near the
// mesh: true, with the plane dot(normal, p) = offset (normal the view
// direction), when a vertex lies less than the near distance in front of the
// eye (or behind it), where the perspective map of kernels/shared/lens.h
// has no meaning or loses precision; the frame then walks the mesh's part
// beyond the plane (mesh/clip.h).  The near distance is 1e-3 of the farthest
// vertex's (vtkRenderer's NearClippingPlaneTolerance for 24-bit depth),
// nudged within [1, 2] times that to the middle of the widest gap between
// vertex depths there, so that the cut passes no vertex closely (a mesh
// wholly behind the eye: the eye plane, which cuts it all away).  False for
// parallel views and eyes well in front of the mesh.
bool near_plane(const TetMesh& mesh, const Camera& camera, std::array<double, 3>& normal,
                double& offset);

// Screen-space vertices for the kernels: 4 reals per vertex (x, y, z, s);
// perspective: (x, y, w, s w), the scalar times the depth (lens.h).
void screen_vertices(const TetMesh& mesh, const Camera& camera, std::vector<float>& out);
void screen_vertices(const TetMesh& mesh, const Camera& camera, std::vector<double>& out);

}  // namespace pray
