#include "view/camera.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <mutex>
#include <thread>

#include "util/error.h"
#include "util/log.h"
#include "util/parallel.h"

namespace pray {
namespace {
constexpr double kDegree = 3.14159265358979323846 / 180.0;

// sin and cos of an angle in degrees, exact at multiples of 90: cos(pi/2)
// is 6e-17 in double, which tilts an "axis-aligned" view by that much and
// lets rays that lie in the plane of a face seen edge-on cross it half-way.
void sincos_degrees(double degrees, double& s, double& c) {
  double r = std::fmod(degrees, 360.0);
  if (r < 0) r += 360.0;
  if (r == 0)
    s = 0, c = 1;
  else if (r == 90)
    s = 1, c = 0;
  else if (r == 180)
    s = 0, c = -1;
  else if (r == 270)
    s = -1, c = 0;
  else
    s = std::sin(r * kDegree), c = std::cos(r * kDegree);
}

// glm::dmat3 takes columns; these are the textbook matrices of (3.1)-(3.3).
glm::dmat3 rx(double degrees) {
  double s, c;
  sincos_degrees(degrees, s, c);
  return glm::dmat3(1, 0, 0, 0, c, s, 0, -s, c);
}
glm::dmat3 ry(double degrees) {
  double s, c;
  sincos_degrees(degrees, s, c);
  return glm::dmat3(c, 0, -s, 0, 1, 0, s, 0, c);
}
glm::dmat3 rz(double degrees) {
  double s, c;
  sincos_degrees(degrees, s, c);
  return glm::dmat3(c, s, 0, -s, c, 0, 0, 0, 1);
}

// Largest value <= x with at most `bits` significant bits.
double round_down_bits(double x, int bits) {
  if (!(x > 0)) return x;
  int e = 0;
  const double m = std::frexp(x, &e);  // x = m 2^e, m in [0.5, 1)
  const double q = std::ldexp(1.0, bits);
  return std::ldexp(std::floor(m * q) / q, e);
}

// Unit vector, or InputError naming `what` when v is (nearly) zero.
glm::dvec3 unit(const glm::dvec3& v, const char* what) {
  const double n = glm::length(v);
  if (!(n > 0) || !std::isfinite(n)) throw InputError(std::string("camera: ") + what);
  return v / n;
}

// x rounded to float.  Through a volatile: GCC 12 at -O2 and above was seen
// to drop a plain double(float(x)) round trip here (after the perspective
// branch joined Camera::to_screen), and the double path then walked
// unrounded positions: the silhouette tests caught it.
inline double round_to_float(double x) {
  volatile float f = float(x);
  return double(f);
}

// The mesh's screen coordinates no larger than this many pixels: the
// traversal's edge values multiply two relative screen coordinates in
// float (predicates.h), exact in sign only while the products stay finite
// (|u| < 2^63).  A view that magnifies the mesh beyond it (a parallel scale
// of 1e-19, a view angle of 1e-300 degrees) is refused instead of losing
// every ray to infinities.
constexpr double kMaxScreenCoordinate = 1099511627776.0;  // 2^40 pixels

// Perspective: a segment's length comes from the difference of the depths
// w = depth_scale / d at its ends.  When w varies across the mesh by less
// than this share of itself (a view angle of a thousandth of a degree from
// far away, a very thin mesh seen face on), float keeps too few of its
// digits for the lengths; double keeps 29 bits more.
constexpr double kFloatDepthSpread = 1.0 / 16384, kDoubleDepthSpread = 1.0 / 8796093022208;

// What a worker saw of its vertices' screen positions: the largest |x| and
// |y| (infinite for a coordinate that is not finite) and the range of w.
struct Reach {
  double far = 0;
  double w_lo = HUGE_VAL, w_hi = -HUGE_VAL;
};

// The bits of a float's magnitude: they order as the magnitudes do, NaN
// and the infinities above every finite value.  The transform keeps its
// running maxima in integers: a chain of floating-point maxima (several
// cycles each) would bound its loop.
inline uint32_t magnitude_bits(float f) {
  uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b & 0x7fffffffu;
}
// A real's bits as a signed integer: positive reals order as their bits.
inline int32_t ordered_bits(float f) {
  int32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}
inline int64_t ordered_bits(double d) {
  int64_t b;
  std::memcpy(&b, &d, sizeof b);
  return b;
}
template <class Real, class Bits>
Real from_bits(Bits b) {
  Real r;
  std::memcpy(&r, &b, sizeof r);
  return r;
}

template <class Real>
void check_view(const std::array<Reach, 4>& parts, const Camera& camera) {
  Reach all;
  for (const Reach& r : parts) {
    all.far = std::max(all.far, r.far);
    all.w_lo = std::min(all.w_lo, r.w_lo), all.w_hi = std::max(all.w_hi, r.w_hi);
  }
  const char* widen = camera.perspective ? "--camera-view-angle" : "--camera-parallel-scale";
  char text[240];
  if (!(all.far <= kMaxScreenCoordinate)) {
    char far[32] = "more than 3.4e+38";  // past float: the coordinates as the kernels hold them
    if (std::isfinite(all.far)) std::snprintf(far, sizeof far, "%.3g", all.far);
    std::snprintf(text, sizeof text,
                  "camera: the view puts the mesh %s pixels out (screen coordinates at most "
                  "2^40): it magnifies the mesh too much; widen %s",
                  far, widen);
    throw InputError(text);
  }
  if (!camera.perspective || !(all.w_lo > 0) || !(all.w_hi >= all.w_lo)) return;
  const double spread = (all.w_hi - all.w_lo) / all.w_hi;
  const bool single = sizeof(Real) == sizeof(float);
  if (!(spread < (single ? kFloatDepthSpread : kDoubleDepthSpread))) return;
  if (spread < std::numeric_limits<Real>::epsilon()) {  // one depth for the whole mesh
    std::snprintf(text, sizeof text,
                  "camera: the mesh's perspective depths differ by %.2g of their size, less than "
                  "%s resolves: the picture would be wrong; render in a parallel view "
                  "(--camera-parallel-scale)%s or widen %s",
                  spread, single ? "float" : "double", single ? ", with --precision double" : "",
                  widen);
    throw InputError(text);
  }
  static std::once_flag warned;
  std::call_once(warned, [&] {
    std::snprintf(text, sizeof text,
                  "camera: the mesh's perspective depths differ by %.2g of their size, too little "
                  "for %s: the picture loses accuracy; render in a parallel view "
                  "(--camera-parallel-scale)%s",
                  spread, single ? "float" : "double", single ? " or with --precision double" : "");
    log_warning(text);
  });
}

template <class Real>
void transform(const TetMesh& mesh, const Camera& camera, std::vector<Real>& out) {
  const size_t n = mesh.vertices.size();
  out.resize(4 * n);
  // Rotation is a small share of a frame (Table 5.6) but trivially parallel.
  const unsigned workers = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  std::array<Reach, 4> reach{};
  using Bits = decltype(ordered_bits(Real()));
  auto work = [&](size_t begin, size_t end, Reach& seen) {
    uint32_t xy = 0;
    Bits w_lo = std::numeric_limits<Bits>::max(), w_hi = std::numeric_limits<Bits>::min();
    for (size_t i = begin; i < end; ++i) {
      const Vertex& v = mesh.vertices[i];
      const glm::dvec3 p = camera.to_screen({v.x, v.y, v.z});
      // x and y rounded to float in both precisions (docs/algorithms.md,
      // "Coverage in float and double"): the entry and exit tests read only
      // x and y, so double then decides coverage on the very coordinates
      // float does, and a pixel centre that lies exactly in a face does so
      // in both and the tie rule decides it alike; where the double position
      // is a hair off a centre that float rounds onto it, the two would
      // decide a silhouette pixel differently.  The depth stays in double
      // (lengths: a short chord near a perspective eye is a difference of
      // nearly equal depths).  Perspective: the depth is w (lens.h) and the
      // scalar slot holds s w, affine in screen space.
      const float x = float(round_to_float(p.x)), y = float(round_to_float(p.y));
      const Real w = Real(p.z);
      out[4 * i + 0] = Real(x);
      out[4 * i + 1] = Real(y);
      out[4 * i + 2] = w;
      out[4 * i + 3] = camera.perspective ? Real(v.s * p.z) : Real(v.s);
      xy = std::max(xy, std::max(magnitude_bits(x), magnitude_bits(y)));
      w_lo = std::min(w_lo, ordered_bits(w)), w_hi = std::max(w_hi, ordered_bits(w));
    }
    seen.far = xy >= 0x7f800000u ? HUGE_VAL : double(from_bits<float>(xy));
    if (begin < end)
      seen.w_lo = double(from_bits<Real>(w_lo)), seen.w_hi = double(from_bits<Real>(w_hi));
  };
  if (n < 200000 || workers == 1) {
    work(0, n, reach[0]);
  } else {
    const size_t chunk = (n + workers - 1) / workers;
    run_on_threads(workers, [&](size_t w) {
      work(std::min(n, w * chunk), std::min(n, (w + 1) * chunk), reach[w]);
    });
  }
  check_view<Real>(reach, camera);
}
}  // namespace

glm::dmat3 rotation_matrix(const ViewAngles& a) {
  return rx(a.rx) * ry(a.ry) * rz(a.rz);
}

Camera fit_camera(const TetMesh& mesh, const ViewAngles& angles, int width, int height) {
  Camera c;
  c.angles = angles;
  c.rotation = rotation_matrix(angles);
  const auto mid = mesh.bounds.center();
  c.center = {mid[0], mid[1], mid[2]};
  c.width = width;
  c.height = height;
  constexpr double kMargin = 0.03;  // of the half-size, on each side
  const double half = 0.5 * std::min(width, height) * (1 - kMargin);
  const double radius = mesh.radius > 0 ? mesh.radius : 1.0;
  c.scale = round_down_bits(half / radius, 4);
  c.origin_x = std::floor(width / 2.0) + 0.5;
  c.origin_y = std::floor(height / 2.0) + 0.5;
  return c;
}

ViewCamera resolve_camera(const CameraRequest& request, const TetMesh& mesh, int width,
                          int height) {
  const ViewCamera& given = request.values;
  ViewCamera c;  // vtkCamera's defaults
  if (request.has_view_up) c.view_up = given.view_up;
  if (request.has_view_angle) c.view_angle = given.view_angle;
  c.parallel = request.has_parallel ? given.parallel : request.has_parallel_scale;
  // ResetCamera: the bounds' centre, half their diagonal (1 when empty).
  const auto mid = mesh.bounds.center();
  const glm::dvec3 centre{mid[0], mid[1], mid[2]};
  const glm::dvec3 extent{mesh.bounds.hi[0] - mesh.bounds.lo[0],
                          mesh.bounds.hi[1] - mesh.bounds.lo[1],
                          mesh.bounds.hi[2] - mesh.bounds.lo[2]};
  double radius = glm::length(extent) / 2;
  if (!(radius > 0)) radius = 0.5;
  c.focal_point = request.has_focal_point ? given.focal_point : centre;
  // A portrait image fits the radius across its width (vtkRenderer::ResetCamera).
  const double aspect = height > 0 ? double(width) / height : 1.0;
  const double half_angle = aspect >= 1 ? c.view_angle * kDegree / 2
                                        : std::atan(std::tan(c.view_angle * kDegree / 2) * aspect);
  c.parallel_scale =
      request.has_parallel_scale ? given.parallel_scale : radius / std::min(aspect, 1.0);
  if (request.has_position) {
    c.position = given.position;
  } else {
    // the view direction is kept (vtkCamera's default looks down -z)
    const double distance = radius / std::sin(half_angle);
    if (!(distance < 1e150)) {  // squared in the view transform: beyond, it overflows
      char text[160];
      std::snprintf(text, sizeof text,
                    "camera: a view angle of %g degrees fits the mesh only from infinitely far; "
                    "widen --camera-view-angle",
                    c.view_angle);
      throw InputError(text);
    }
    c.position = c.focal_point + distance * glm::dvec3(0, 0, 1);
  }
  const glm::dvec3 back = c.position - c.focal_point;
  if (!(glm::length(back) > 0))
    throw InputError("camera: the position and the focal point are the same point");
  unit(c.view_up, "the view up vector is zero");
  if (glm::length(glm::cross(unit(back, "no view direction"), unit(c.view_up, "no view up"))) <
      1e-9)
    throw InputError("camera: the view up vector is parallel to the view direction");
  return c;
}

ViewCamera orbit(const ViewCamera& camera, double degrees) {
  if (degrees == 0) return camera;
  // Rodrigues' rotation of the position about the axis view_up through the
  // focal point, right-handed (vtkCamera::Azimuth).
  double s, c;
  sincos_degrees(degrees, s, c);
  const glm::dvec3 k = unit(camera.view_up, "the view up vector is zero");
  const glm::dvec3 v = camera.position - camera.focal_point;
  const glm::dvec3 turned = v * c + glm::cross(k, v) * s + k * glm::dot(k, v) * (1 - c);
  ViewCamera out = camera;
  out.position = camera.focal_point + turned;
  return out;
}

Camera view_camera(const ViewCamera& v, int width, int height) {
  Camera c;
  c.width = width;
  c.height = height;
  // vtkCamera's view transform: backward = position - focal point, right =
  // view up x backward, up = backward x right (view up orthogonalised).
  const glm::dvec3 back = unit(v.position - v.focal_point, "no view direction");
  const glm::dvec3 right = unit(glm::cross(v.view_up, back), "view up parallel to the view");
  const glm::dvec3 up = glm::cross(back, right);
  c.rotation = glm::dmat3(right, up, back);  // columns
  c.origin_x = width / 2.0;
  c.origin_y = height / 2.0;
  if (v.parallel) {
    if (!(v.parallel_scale > 0) || !std::isfinite(v.parallel_scale))
      throw InputError("camera: the parallel scale must be > 0");
    c.center = v.focal_point;
    c.scale = height / (2 * v.parallel_scale);
    return c;
  }
  if (!(v.view_angle > 0 && v.view_angle < 180))
    throw InputError("camera: the view angle must lie in (0, 180) degrees");
  c.perspective = true;
  c.center = v.position;
  c.scale = height / (2 * std::tan(v.view_angle * kDegree / 2));
  c.depth_scale = glm::length(v.position - v.focal_point);
  return c;
}

bool near_plane(const TetMesh& mesh, const Camera& camera, std::array<double, 3>& normal,
                double& offset) {
  if (!camera.perspective || mesh.vertices.empty()) return false;
  const glm::dvec3 forward = -camera.rotation[2];
  std::vector<double> depth(mesh.vertices.size());
  double nearest = std::numeric_limits<double>::infinity(), far = 0;
  for (size_t i = 0; i < depth.size(); ++i) {
    const Vertex& v = mesh.vertices[i];
    depth[i] = glm::dot(glm::dvec3(v.x, v.y, v.z) - camera.center, forward);
    nearest = std::min(nearest, depth[i]);
    far = std::max(far, depth[i]);
  }
  normal = {forward.x, forward.y, forward.z};
  if (!(far > 0)) {  // the whole mesh behind the eye: the plane through it cuts all away
    offset = glm::dot(forward, camera.center);
    return true;
  }
  const double lo = 1e-3 * far;
  if (nearest > lo) return false;  // all in front: no plane
  // the widest gap between the vertex depths in [lo, 2 lo]: the cut in its middle
  std::vector<double> within{lo, 2 * lo};
  for (const double d : depth)
    if (d > lo && d < 2 * lo) within.push_back(d);
  std::sort(within.begin(), within.end());
  double best = 1.5 * lo, gap = -1;
  for (size_t i = 0; i + 1 < within.size(); ++i)
    if (within[i + 1] - within[i] > gap) {
      gap = within[i + 1] - within[i];
      best = 0.5 * (within[i] + within[i + 1]);
    }
  offset = glm::dot(forward, camera.center) + best;
  return true;
}

void screen_vertices(const TetMesh& mesh, const Camera& camera, std::vector<float>& out) {
  transform(mesh, camera, out);
}
void screen_vertices(const TetMesh& mesh, const Camera& camera, std::vector<double>& out) {
  transform(mesh, camera, out);
}

}  // namespace pray
