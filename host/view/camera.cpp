#include "view/camera.h"

#include <algorithm>
#include <cmath>
#include <thread>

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

template <class Real>
void transform(const TetMesh& mesh, const Camera& camera, std::vector<Real>& out) {
  const size_t n = mesh.vertices.size();
  out.resize(4 * n);
  // Rotation is a small share of a frame (Table 5.6) but trivially parallel.
  const unsigned workers = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  auto work = [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const Vertex& v = mesh.vertices[i];
      const glm::dvec3 p = camera.to_screen({v.x, v.y, v.z});
      // Rounded to float in both precisions (docs/algorithms.md, "Coverage
      // in float and double"): double then walks the very coordinates float
      // walks, so a pixel centre that lies exactly in a face does so in both
      // and the tie rule decides it alike; where the double position is a
      // hair off a centre that float rounds onto it, the two would decide a
      // silhouette pixel differently.
      out[4 * i + 0] = Real(float(p.x));
      out[4 * i + 1] = Real(float(p.y));
      out[4 * i + 2] = Real(float(p.z));
      out[4 * i + 3] = Real(v.s);
    }
  };
  if (n < 200000 || workers == 1) {
    work(0, n);
    return;
  }
  const size_t chunk = (n + workers - 1) / workers;
  run_on_threads(workers,
                 [&](size_t w) { work(std::min(n, w * chunk), std::min(n, (w + 1) * chunk)); });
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

void screen_vertices(const TetMesh& mesh, const Camera& camera, std::vector<float>& out) {
  transform(mesh, camera, out);
}
void screen_vertices(const TetMesh& mesh, const Camera& camera, std::vector<double>& out) {
  transform(mesh, camera, out);
}

}  // namespace pray
