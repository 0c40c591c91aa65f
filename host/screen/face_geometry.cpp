#include "screen/face_geometry.h"

#include <algorithm>
#include <cmath>

namespace pray {

template <class Real>
int screen_face(const TetMesh& mesh, const std::vector<Real>& screen, int32_t code, double* x,
                double* y, double* z) {
  const PrayTet& t = mesh.tets[size_t(pray_face_tet(code))];
  const int f = pray_face_local(code);
  bool finite = true;
  for (int k = 0; k < 3; ++k) {
    const Real* q = &screen[4 * size_t(t.v[pray_face_local_vertex(f, k)])];
    x[k] = double(q[0]), y[k] = double(q[1]), z[k] = double(q[2]);
    finite = finite && std::isfinite(x[k]) && std::isfinite(y[k]) && std::isfinite(z[k]);
  }
  if (!finite) return -1;
  const double ux = x[1] - x[0], uy = y[1] - y[0], vx = x[2] - x[0], vy = y[2] - y[0];
  const double area2 = ux * vy - uy * vx;
  const double slack = 1e-9 * (std::fabs(ux * vy) + std::fabs(uy * vx));
  return area2 > slack ? 1 : (area2 < -slack ? -1 : 0);
}

PlaneDepth plane_depth(const double* x, const double* y, const double* z, double px, double py) {
  PlaneDepth d;
  const double ax = x[1] - x[0], ay = y[1] - y[0], bx = x[2] - x[0], by = y[2] - y[0];
  const double det = ax * by - bx * ay;
  if (!(std::fabs(det) > 0)) {
    d.edge_on = true;
    return d;
  }
  const double b1 = ((px - x[0]) * by - bx * (py - y[0])) / det;
  const double b2 = (ax * (py - y[0]) - (px - x[0]) * ay) / det;
  d.depth = z[0] + b1 * (z[1] - z[0]) + b2 * (z[2] - z[0]);
  d.inside = b1 >= 0 && b2 >= 0 && b1 + b2 <= 1;
  return d;
}

bool pixel_box(const double* x, const double* y, int width, int height,
               std::array<int32_t, 4>& box) {
  const double minx = std::min({x[0], x[1], x[2]}), maxx = std::max({x[0], x[1], x[2]});
  const double miny = std::min({y[0], y[1], y[2]}), maxy = std::max({y[0], y[1], y[2]});
  const double c0 = std::ceil(minx - 0.5), c1 = std::floor(maxx - 0.5);
  const double r0 = std::ceil(height - 0.5 - maxy), r1 = std::floor(height - 0.5 - miny);
  if (c1 < 0 || r1 < 0 || c0 > width - 1 || r0 > height - 1 || c0 > c1 || r0 > r1) return false;
  box = {int32_t(std::max(c0, 0.0)), int32_t(std::max(r0, 0.0)), int32_t(std::min(c1, width - 1.0)),
         int32_t(std::min(r1, height - 1.0))};
  return true;
}

template int screen_face<float>(const TetMesh&, const std::vector<float>&, int32_t, double*,
                                double*, double*);
template int screen_face<double>(const TetMesh&, const std::vector<double>&, int32_t, double*,
                                 double*, double*);

}  // namespace pray
