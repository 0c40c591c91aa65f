#include "plan/estimate_warp.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <thread>

#include "shared/types.h"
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

// The stopped rays' per-pixel weight, mean cost and gap fill, kept between
// frames as the rasters are.
struct WarpScratch {
  std::vector<float> weight, value, walked, fill, seen;
};
WarpScratch& warp_scratch() {
  thread_local WarpScratch scratch;
  return scratch;
}

// Pixels whose rays enter by a face the last frame saw edge-on or from
// behind (`newly_seen`), where no stopped ray landed: a ray there that the
// cut-off will stop costs what its neighbours' stopped rays cost (its cost
// is the ray's, not the matter's; matter behind a new face is carried by
// the rays that crossed it, as mass).  `fill` gets, for each such pixel,
// the stopped rays' mean cost `value` of the nearest pixel along its row
// that they cover (`covered`) and that is not newly seen (the mean of the
// two sides at equal distance), within kReach; failing that, along its
// column; NaN elsewhere.  Where the pixel's ray has only `fresh_path`
// world units to walk (not NaN) and the neighbour's rays walked `walked`
// before they stopped, the value shrinks by their ratio (a ray that leaves
// the mesh before the cut-off stops it costs its path's share).
void newly_seen_values(const uint8_t* newly_seen, const float* fresh_path, int w, int h,
                       size_t bands, const std::function<bool(size_t)>& covered,
                       const std::vector<float>& value, const std::vector<float>& walked,
                       std::vector<float>& fill) {
  constexpr int kReach = 64;
  fill.assign(size_t(w) * size_t(h), std::numeric_limits<float>::quiet_NaN());
  const auto source = [&](size_t i) { return !(newly_seen[i] & kPixelNewlySeen) && covered(i); };
  const auto wanted = [&](size_t i) { return (newly_seen[i] & kPixelNewlySeen) && !covered(i); };
  // pixel i's value from source j
  const auto from = [&](size_t i, size_t j) {
    const float p = fresh_path ? fresh_path[i] : std::numeric_limits<float>::quiet_NaN();
    return walked[j] > 0 && p < walked[j] ? value[j] * p / walked[j] : value[j];
  };
  // The value nearest index k of a line of n pixels, at(0..n-1), within
  // kReach (NaN where none): the nearer side, both when they are as near.
  const auto nearest = [&](int n, int k, const auto& at) {
    int before = -1, after = -1;
    for (int d = 1; d <= kReach && before < 0 && after < 0; ++d) {
      if (k - d >= 0 && source(at(k - d))) before = k - d;
      if (k + d < n && source(at(k + d))) after = k + d;
    }
    const size_t i = at(k);
    if (before >= 0 && after >= 0) return 0.5f * (from(i, at(before)) + from(i, at(after)));
    if (before >= 0) return from(i, at(before));
    if (after >= 0) return from(i, at(after));
    return std::numeric_limits<float>::quiet_NaN();
  };
  run_on_threads(bands, [&](size_t b) {
    const int r0 = int(size_t(h) * b / bands), r1 = int(size_t(h) * (b + 1) / bands);
    for (int r = r0; r < r1; ++r) {
      const auto at = [&](int k) { return size_t(r) * size_t(w) + size_t(k); };
      for (int c = 0; c < w; ++c)
        if (wanted(at(c))) fill[at(c)] = nearest(w, c, at);
    }
  });
  run_on_threads(bands, [&](size_t b) {
    const int c0 = int(size_t(w) * b / bands), c1 = int(size_t(w) * (b + 1) / bands);
    for (int c = c0; c < c1; ++c) {
      const auto at = [&](int k) { return size_t(k) * size_t(w) + size_t(c); };
      for (int r = 0; r < h; ++r)
        if (wanted(at(r)) && std::isnan(fill[at(r)])) fill[at(r)] = nearest(h, r, at);
    }
  });
}

}  // namespace

void warp_costs(const std::vector<double>& cost, const RayPaths& rays, const Camera& from,
                const Camera& to, int sub_points, std::vector<double>& out,
                const uint8_t* newly_seen, const float* fresh_path) {
  const float* const depth = rays.entry_depth;
  const float* const path = rays.path;
  const uint8_t* const status = rays.status;
  const int w = to.width, h = to.height;
  const size_t pixels = size_t(w) * size_t(h);
  const size_t sources = size_t(from.width) * size_t(from.height);
  const int k_points = std::max(1, sub_points);
  const auto terminated = [status](size_t i) {
    return status && (status[i] & PRAY_RAY_TERMINATED) != 0;
  };
  // pixel i's ray has a last span apart from its first (RayPaths)
  const auto two_spans = [&rays, path = rays.path](size_t i) {
    return rays.last_depth && rays.path_before_last && path && std::isfinite(rays.last_depth[i]) &&
           rays.path_before_last[i] > 0 && rays.path_before_last[i] < path[i];
  };
  bool any_terminated = false;
  for (size_t i = 0; i < sources && !any_terminated; ++i) any_terminated = terminated(i);
  // parallel to parallel, screen (x, y, z) of `from` -> screen of `to` is
  // affine: q = o + x ex + y ey + z ez
  const glm::dvec3 o = to.to_screen(from.from_screen(0, 0, 0));
  const glm::dvec3 ex = to.to_screen(from.from_screen(1, 0, 0)) - o;
  const glm::dvec3 ey = to.to_screen(from.from_screen(0, 1, 0)) - o;
  const glm::dvec3 ez = to.to_screen(from.from_screen(0, 0, 1)) - o;
  // A perspective camera on either side makes the map projective: each
  // point is carried through the world (view/camera.h), along the ray from
  // `from`'s eye (or its view direction) through the pixel centre.
  const bool projective = from.perspective || to.perspective;
  // The screen point of `to` (x, y; z > 0 in front of a perspective eye)
  // of the point `along` world units past the entry of pixel (x, y)'s ray,
  // whose entry depth is `entry` (NaN: unknown; the walked path of length
  // `length` is then centred on the depth of the camera's centre, or for a
  // perspective camera on the focal depth, screen depth 1).
  const auto carry = [&](float x, float y, float entry, float length, double along) {
    const bool known = std::isfinite(entry);
    if (!projective) {
      const double z = (known ? double(entry) : 0.5 * double(length)) - along;
      return o + double(x) * ex + double(y) * ey + z * ez;
    }
    const double z = known ? double(entry) : from.perspective ? 1.0 : 0.0;
    const glm::dvec3 on = from.from_screen(x, y, z);
    const glm::dvec3 ahead =
        from.perspective ? on - from.center : from.from_screen(x, y, z - 1.0) - on;
    const glm::dvec3 u = ahead / glm::length(ahead);
    const glm::dvec3 start = known ? on : on - u * (0.5 * double(length));
    glm::dvec3 q = to.to_screen(start + u * along);
    if (to.perspective && !(q.z > 0)) q.x = q.y = std::numeric_limits<double>::quiet_NaN();
    return q;
  };
  // Bands of source rows on threads (as many as the machine has, at most
  // 4), each splatting into float rasters of its own (half the bytes of
  // doubles: the rasters stay in cache longer): the mass of rays that ran
  // to their end, and, when some ray stopped at the opacity cut-off, the
  // cost of those rays and the density of all rays.  The rasters are summed
  // in band order (the result depends on the band count only).
  const size_t threads = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  const size_t bands = from.height >= 256 ? threads : 1;
  const size_t layers = any_terminated ? 5 : 2;
  std::vector<std::vector<float>>& part = band_rasters();
  part.resize(bands);
  // Splats `share` bilinearly onto the four pixel centres nearest screen
  // point (qx, qy) of `to` (NaN: nowhere).
  const auto splat = [w, h](float* dst, float qx, float qy, float share) {
    // pixel (c, r) has its centre at (c + 1/2, h - r - 1/2)
    const float fc = qx - 0.5f, fr = float(h) - qy - 0.5f;
    if (!(fc > -1.0f && fr > -1.0f && fc < float(w) && fr < float(h))) return;
    const int c0 = int(std::floor(fc)), r0 = int(std::floor(fr));
    const float tx = fc - float(c0), ty = fr - float(r0);
    const float top = share * (1 - ty), bottom = share * ty;
    float* at = dst + (ptrdiff_t(r0) * w + c0);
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
  run_on_threads(bands, [&](size_t b) {
    std::vector<float>& raster = part[b];
    raster.assign(layers * pixels, 0.0f);
    float* const mass = raster.data();
    float* const stopped = any_terminated ? mass + pixels : nullptr;
    float* const density = any_terminated ? mass + 2 * pixels : nullptr;
    float* const stopped_path = any_terminated ? mass + 3 * pixels : nullptr;
    float* const mass_path = mass + (layers - 1) * pixels;
    const int row0 = int(size_t(from.height) * b / bands);
    const int row1 = int(size_t(from.height) * (b + 1) / bands);
    const float inv_k = 1.0f / float(k_points);
    for (int row = row0; row < row1; ++row) {
      const float y = float(from.pixel_y(row));
      for (int col = 0; col < from.width; ++col) {
        const size_t i = size_t(row) * size_t(from.width) + size_t(col);
        if (!(cost[i] > 0)) continue;
        const float length = path ? path[i] : 0.0f;
        const float entry = depth ? depth[i] : std::numeric_limits<float>::quiet_NaN();
        const float x = float(from.pixel_x(col));
        if (any_terminated) {  // every ray counts once at its walked path's middle
          const glm::dvec3 q = carry(x, y, entry, length, 0.5 * double(length));
          splat(density, float(q.x), float(q.y), 1.0f);
          if (terminated(i)) {
            // A ray stopped by the opacity cut-off costs what its first
            // few units of opacity cost, whatever the ray count there: its
            // cost moves as a value (per ray, averaged over the rays that
            // land on a pixel), not as mass.  A face turning towards the
            // eye covers more pixels, each ray costing as much as before.
            splat(stopped, float(q.x), float(q.y), float(cost[i]));
            splat(stopped_path, float(q.x), float(q.y), length);
            continue;
          }
        }
        // Two spans (RayPaths): the first `before` long from the entry, the
        // last from the last entry; the points shared by their lengths, at
        // least one each.
        const float before = two_spans(i) ? rays.path_before_last[i] : 0.0f;
        const int k_first = before > 0
                                ? std::clamp(int(std::lround(float(k_points) * before / length)), 1,
                                             std::max(1, k_points - 1))
                                : k_points;
        // `k` points along the span of length `span` from depth `from_depth`,
        // `share` of the ray's cost each
        const auto spread = [&](float from_depth, float span, int k, float share) {
          if (projective) {
            for (int j = 0; j < k; ++j) {
              const glm::dvec3 q = carry(x, y, from_depth, span, (j + 0.5) * double(span) / k);
              splat(mass, float(q.x), float(q.y), share);
              splat(mass_path, float(q.x), float(q.y), span / float(k));
            }
            return;
          }
          // the first point, from_depth - span / (2 k) deep, then steps of
          // span / k towards -z (rays travel towards -z)
          const float e = std::isfinite(from_depth) ? from_depth : span / 2;
          const float z0 = e - 0.5f * span / float(k), dz = -span / float(k);
          float qx = float(o.x) + x * float(ex.x) + y * float(ey.x) + z0 * float(ez.x);
          float qy = float(o.y) + x * float(ex.y) + y * float(ey.y) + z0 * float(ez.y);
          const float sx = dz * float(ez.x), sy = dz * float(ez.y);
          for (int j = 0; j < k; ++j, qx += sx, qy += sy) {
            splat(mass, qx, qy, share);
            splat(mass_path, qx, qy, span / float(k));
          }
        };
        if (before > 0 && k_first < k_points) {
          const float c = float(cost[i]);
          spread(entry, before, k_first, c * before / length / float(k_first));
          spread(rays.last_depth[i], length - before, k_points - k_first,
                 c * (length - before) / length / float(k_points - k_first));
        } else {
          spread(entry, length, k_points, float(cost[i]) * inv_k);
        }
      }
    }
  });
  const auto sum = [&](size_t layer, size_t i) {
    float s = 0;
    for (size_t b = 0; b < bands; ++b) s += part[b][layer * pixels + i];
    return s;
  };
  out.resize(pixels);
  // no face covers it: the ray will miss the mesh, whatever the splat left
  const auto missed = [newly_seen](size_t i) {
    return newly_seen && !(newly_seen[i] & kPixelCovered);
  };
  // The mass; none on pixels that will miss the mesh: the fringe of a
  // silhouette that the bilinear splat reached (the estimate error counts
  // each of them as a whole miss; moved to the covered pixels beside them
  // instead, the bracket's error rose).
  for (size_t i = 0; i < pixels; ++i) out[i] = missed(i) ? 0.0 : double(sum(0, i));
  // On the silhouette's inner edge (a grazing ray, shorter than the ones
  // whose mass the splat spread there): the mass's cost per unit of path
  // times the pixel's own path to its first exit, where that is less.
  if (newly_seen && fresh_path)
    for (size_t i = 0; i < pixels; ++i) {
      if (!(newly_seen[i] & kPixelEdge) || !(fresh_path[i] >= 0)) continue;
      const double walked = sum(layers - 1, i);
      if (walked > 0) out[i] = std::min(out[i], out[i] / walked * double(fresh_path[i]));
    }
  if (!any_terminated) return;
  // A pixel is covered where the rays landing on it weigh kCovered or more
  // (a ray's bilinear weights sum to 1; a face turning towards the eye
  // spreads its rays apart, a silhouette's fringe gets fractions).  The
  // stopped rays' cost there is their mean; elsewhere their mass.  An
  // uncovered pixel with covered pixels on both sides within kGap along its
  // row takes the value interpolated between the nearest two; then along
  // columns, between pixels covered or so filled (rays spread apart up to
  // kGap times, in both directions).
  constexpr float kCovered = 0.25f;
  constexpr int kGap = 4;
  WarpScratch& x = warp_scratch();
  x.weight.resize(pixels);
  x.value.resize(pixels);
  x.walked.resize(pixels);
  x.fill.resize(pixels);
  const auto covered = [&](size_t i) { return x.weight[i] >= kCovered; };
  // Rows in bands: the sums, then each row's gaps.
  run_on_threads(bands, [&](size_t b) {
    const int r0 = int(size_t(h) * b / bands), r1 = int(size_t(h) * (b + 1) / bands);
    for (int r = r0; r < r1; ++r) {
      const size_t row = size_t(r) * size_t(w);
      int last = -1;  // the row's last covered column
      for (int c = 0; c < w; ++c) {
        const size_t i = row + size_t(c);
        const float weight = sum(2, i), t = sum(1, i);
        x.weight[i] = weight;
        x.value[i] = weight >= kCovered ? t / weight : t;
        x.walked[i] = weight >= kCovered ? sum(3, i) / weight : 0.0f;
        x.fill[i] = std::numeric_limits<float>::quiet_NaN();
        if (!(weight >= kCovered)) continue;
        if (last >= 0 && c - last > 1 && c - last - 1 <= kGap) {
          const float a = x.value[row + size_t(last)], d = x.value[i] - a;
          for (int g = last + 1; g < c; ++g)
            x.fill[row + size_t(g)] = a + d * float(g - last) / float(c - last);
        }
        last = c;
      }
    }
  });
  // Columns in bands of columns, walked row by row (in the rasters' order):
  // each column's gaps between pixels covered or filled along their rows.
  run_on_threads(bands, [&](size_t b) {
    const int c0 = int(size_t(w) * b / bands), c1 = int(size_t(w) * (b + 1) / bands);
    std::vector<int> last(size_t(c1 - c0), -1);       // each column's last known row
    std::vector<float> known(size_t(c1 - c0), 0.0f);  // and its value
    for (int r = 0; r < h; ++r)
      for (int c = c0; c < c1; ++c) {
        const size_t i = size_t(r) * size_t(w) + size_t(c);
        const bool filled = !std::isnan(x.fill[i]);
        if (!covered(i) && !filled) continue;
        const float v = covered(i) ? x.value[i] : x.fill[i];
        int& l = last[size_t(c - c0)];
        if (l >= 0 && r - l > 1 && r - l - 1 <= kGap) {
          const float a = known[size_t(c - c0)], d = v - a;
          for (int g = l + 1; g < r; ++g)
            x.fill[size_t(g) * size_t(w) + size_t(c)] = a + d * float(g - l) / float(r - l);
        }
        l = r;
        known[size_t(c - c0)] = v;
      }
  });
  if (newly_seen)
    newly_seen_values(newly_seen, fresh_path, w, h, bands, covered, x.value, x.walked, x.seen);
  for (size_t i = 0; i < pixels; ++i) {
    if (missed(i)) continue;
    const float gap = x.fill[i], seen = newly_seen ? x.seen[i] : gap;
    out[i] += double(covered(i)          ? x.value[i]
                     : !std::isnan(seen) ? std::max(seen, std::isnan(gap) ? 0.0f : gap)
                     : !std::isnan(gap)  ? gap
                                         : x.value[i]);
  }
}

}  // namespace pray
