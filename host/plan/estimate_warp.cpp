#include "plan/estimate_warp.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include "util/parallel.h"

namespace pray {
namespace {

// The bands' rasters, kept between frames (a frame's warp would otherwise
// map and fault in its rasters again).  One planner warps at a time per
// thread that calls it.
std::vector<std::vector<float>>& band_rasters() {
  thread_local std::vector<std::vector<float>> rasters;
  return rasters;
}

}  // namespace

void warp_costs(const std::vector<double>& cost, const float* depth, const float* path,
                const Camera& from, const Camera& to, int sub_points, std::vector<double>& out) {
  const int w = to.width, h = to.height;
  const size_t pixels = size_t(w) * size_t(h);
  const int k_points = std::max(1, sub_points);
  // parallel to parallel, screen (x, y, z) of `from` -> screen of `to` is
  // affine: q = o + x ex + y ey + z ez
  const glm::dvec3 o = to.to_screen(from.from_screen(0, 0, 0));
  const glm::dvec3 ex = to.to_screen(from.from_screen(1, 0, 0)) - o;
  const glm::dvec3 ey = to.to_screen(from.from_screen(0, 1, 0)) - o;
  const glm::dvec3 ez = to.to_screen(from.from_screen(0, 0, 1)) - o;
  // Bands of source rows on threads (as many as the machine has, at most
  // 4), each splatting into a float raster of its own (half the bytes of
  // doubles: the rasters stay in cache longer); the rasters are summed in
  // band order into `out` (the result depends on the band count only).
  const size_t threads = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  const size_t bands = from.height >= 256 ? threads : 1;
  std::vector<std::vector<float>>& part = band_rasters();
  part.resize(bands);
  // Splats `share` bilinearly onto the four pixel centres nearest screen
  // point (qx, qy) of `to`.
  const auto splat = [w, h](std::vector<float>& dst, float qx, float qy, float share) {
    // pixel (c, r) has its centre at (c + 1/2, h - r - 1/2)
    const float fc = qx - 0.5f, fr = float(h) - qy - 0.5f;
    if (!(fc > -1.0f && fr > -1.0f && fc < float(w) && fr < float(h))) return;
    const int c0 = int(std::floor(fc)), r0 = int(std::floor(fr));
    const float tx = fc - float(c0), ty = fr - float(r0);
    const float top = share * (1 - ty), bottom = share * ty;
    float* at = dst.data() + (ptrdiff_t(r0) * w + c0);
    const bool left = c0 >= 0, right = c0 + 1 < w;
    if (r0 >= 0) {
      if (left) at[0] += top * (1 - tx);
      if (right) at[1] += top * tx;
    }
    if (r0 + 1 < h) {
      if (left) at[w] += bottom * (1 - tx);
      if (right) at[w + 1] += bottom * tx;
    }
  };
  // A perspective camera on either side makes the map projective: each
  // point is carried through the world (view/camera.h), along the ray from
  // `from`'s eye (or its view direction) through the pixel centre.
  const bool projective = from.perspective || to.perspective;
  run_on_threads(bands, [&](size_t b) {
    std::vector<float>& dst = part[b];
    dst.assign(pixels, 0.0f);
    const int row0 = int(size_t(from.height) * b / bands);
    const int row1 = int(size_t(from.height) * (b + 1) / bands);
    const float inv_k = 1.0f / float(k_points);
    for (int row = row0; row < row1; ++row) {
      const float y = float(from.pixel_y(row));
      for (int col = 0; col < from.width; ++col) {
        const size_t i = size_t(row) * size_t(from.width) + size_t(col);
        if (!(cost[i] > 0)) continue;
        const float length = path ? path[i] : 0.0f;
        const bool known = depth && std::isfinite(depth[i]);
        const float share = float(cost[i]) * inv_k;
        const float x = float(from.pixel_x(col));
        if (projective) {
          // The entry point, or (depth unknown) the ray centred on the
          // focal depth (perspective: screen depth 1) or the centre's.
          const double z = known ? double(depth[i]) : from.perspective ? 1.0 : 0.0;
          const glm::dvec3 on = from.from_screen(x, y, z);
          const glm::dvec3 ahead =
              from.perspective ? on - from.center : from.from_screen(x, y, z - 1.0) - on;
          const glm::dvec3 u = ahead / glm::length(ahead);
          const glm::dvec3 entry = known ? on : on - u * (0.5 * double(length));
          for (int k = 0; k < k_points; ++k) {
            const glm::dvec3 q =
                to.to_screen(entry + u * ((k + 0.5) * double(length) / double(k_points)));
            if (to.perspective && !(q.z > 0)) continue;  // behind the new eye
            splat(dst, float(q.x), float(q.y), share);
          }
          continue;
        }
        const float entry = known ? depth[i] : length / 2;
        // the first point, entry - length / (2 k_points) deep, then steps of
        // length / k_points towards -z (rays travel towards -z)
        const float z0 = entry - 0.5f * length * inv_k, dz = -length * inv_k;
        float qx = float(o.x) + x * float(ex.x) + y * float(ey.x) + z0 * float(ez.x);
        float qy = float(o.y) + x * float(ex.y) + y * float(ey.y) + z0 * float(ez.y);
        const float sx = dz * float(ez.x), sy = dz * float(ez.y);
        for (int k = 0; k < k_points; ++k, qx += sx, qy += sy) splat(dst, qx, qy, share);
      }
    }
  });
  out.resize(pixels);
  for (size_t i = 0; i < pixels; ++i) {
    double sum = 0;
    for (size_t b = 0; b < bands; ++b) sum += double(part[b][i]);
    out[i] = sum;
  }
}

}  // namespace pray
