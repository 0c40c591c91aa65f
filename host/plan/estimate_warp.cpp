#include "plan/estimate_warp.h"

#include <cmath>

#include "util/parallel.h"

namespace pray {

void warp_costs(const std::vector<double>& cost, const float* depth, const float* path,
                const Camera& from, const Camera& to, int sub_points, std::vector<double>& out) {
  const int w = to.width, h = to.height;
  const size_t pixels = size_t(w) * size_t(h);
  const int k_points = std::max(1, sub_points);
  // screen (x, y, z) of `from` -> screen of `to` is affine: q = o + x ex + y ey + z ez
  const glm::dvec3 o = to.to_screen(from.from_screen(0, 0, 0));
  const glm::dvec3 ex = to.to_screen(from.from_screen(1, 0, 0)) - o;
  const glm::dvec3 ey = to.to_screen(from.from_screen(0, 1, 0)) - o;
  const glm::dvec3 ez = to.to_screen(from.from_screen(0, 0, 1)) - o;
  // Bands of source rows on threads, each splatting into its own raster;
  // the rasters are summed in a fixed order (the result does not depend on
  // the thread count's timing, only on the count).
  const size_t bands = from.height >= 256 ? 4 : 1;
  std::vector<std::vector<double>> part(bands);
  run_on_threads(bands, [&](size_t b) {
    std::vector<double>& dst = b == 0 ? out : part[b];
    dst.assign(pixels, 0.0);
    const int row0 = int(size_t(from.height) * b / bands);
    const int row1 = int(size_t(from.height) * (b + 1) / bands);
    for (int row = row0; row < row1; ++row)
      for (int col = 0; col < from.width; ++col) {
        const size_t i = size_t(row) * size_t(from.width) + size_t(col);
        if (!(cost[i] > 0)) continue;
        const float length = path ? path[i] : 0.0f;
        const float entry = depth && std::isfinite(depth[i]) ? depth[i] : length / 2;
        const float share = float(cost[i]) / float(k_points);
        // the first point, entry - length / (2 k_points) deep, then steps of
        // length / k_points towards -z (rays travel towards -z)
        const float x = float(from.pixel_x(col)), y = float(from.pixel_y(row));
        const float z0 = entry - 0.5f * length / float(k_points), dz = -length / float(k_points);
        float qx = float(o.x) + x * float(ex.x) + y * float(ey.x) + z0 * float(ez.x);
        float qy = float(o.y) + x * float(ex.y) + y * float(ey.y) + z0 * float(ez.y);
        const float sx = dz * float(ez.x), sy = dz * float(ez.y);
        for (int k = 0; k < k_points; ++k, qx += sx, qy += sy) {
          // pixel (c, r) has its centre at (c + 1/2, h - r - 1/2)
          const float fc = qx - 0.5f, fr = float(h) - qy - 0.5f;
          if (!(fc > -1.0f && fr > -1.0f && fc < float(w) && fr < float(h))) continue;
          const int c0 = int(std::floor(fc)), r0 = int(std::floor(fr));
          const float tx = fc - float(c0), ty = fr - float(r0);
          const float weights[4] = {(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty};
          for (int n = 0; n < 4; ++n) {
            const int c = c0 + (n & 1), r = r0 + (n >> 1);
            if (c < 0 || r < 0 || c >= w || r >= h) continue;
            dst[size_t(r) * size_t(w) + size_t(c)] += double(share * weights[n]);
          }
        }
      }
  });
  for (size_t b = 1; b < bands; ++b)
    for (size_t i = 0; i < pixels; ++i) out[i] += part[b][i];
}

}  // namespace pray
