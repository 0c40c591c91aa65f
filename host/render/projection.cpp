#include "render/projection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <thread>

#include "tiling/quadtree.h"
#include "util/error.h"
#include "util/kernel_math.h"
#include "util/memory.h"
#include "util/parallel.h"
#include "util/timer.h"

namespace pray {

namespace {

// Boundary face `code`'s screen triangle under `screen` (x, y, z of its
// corners) and which way it faces: 1 towards the viewer, 0 edge-on (twice
// its signed area, outward order, within a relative 1e-9 of zero), -1 away
// or not finite.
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

// The pixels whose centre (c + 0.5, height - r - 0.5) can lie in the
// triangle: col0, row0, col1, row1 (inclusive) within the image; false when
// none.
// The depth at the pixel centre (px, py) of the plane through a face's
// screen corners (x, y, z), by the centre's barycentric weights in the
// screen triangle; whether the centre is inside it (edges included); and
// whether the face is edge-on (no plane: depth and inside are not set).
struct PlaneDepth {
  double depth = 0;
  bool inside = false, edge_on = false;
};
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

}  // namespace

template <class Real>
VisibleFaces find_visible_faces(const TetMesh& mesh, const std::vector<Real>& screen, int width,
                                int height) {
  struct Candidate {
    float depth;
    int32_t code;
    std::array<int32_t, 4> box;
  };
  std::vector<Candidate> found;
  found.reserve(mesh.external_faces.size() / 2 + 1);
  for (const int32_t code : mesh.external_faces) {
    double x[3], y[3], z[3];
    // Faces seen edge-on are kept (the per-ray test in pray_ray_enter
    // decides), only clearly back-facing ones are dropped.
    std::array<int32_t, 4> box;
    if (screen_face(mesh, screen, code, x, y, z) < 0 || !pixel_box(x, y, width, height, box))
      continue;
    found.push_back({float(std::max({z[0], z[1], z[2]})), code, box});
  }
  std::sort(found.begin(), found.end(), [](const Candidate& a, const Candidate& b) {
    return a.depth != b.depth ? a.depth > b.depth : a.code < b.code;
  });
  VisibleFaces out;
  out.code.reserve(found.size());
  out.box.reserve(found.size());
  out.depth.reserve(found.size());
  for (const auto& c : found) {
    out.code.push_back(c.code);
    out.box.push_back(c.box);
    out.depth.push_back(c.depth);
  }
  return out;
}

void faces_for_tile(const VisibleFaces& faces, const Tile& tile, std::vector<int32_t>& out) {
  out.clear();
  for (size_t i = 0; i < faces.size(); ++i) {
    const auto& b = faces.box[i];
    if (tile.intersects(b[0], b[1], b[2], b[3])) out.push_back(int32_t(i));
  }
}

void device_candidates(const VisibleFaces& faces, const std::vector<Tile>& tiles,
                       const std::vector<int>& list, ProjectionScheme scheme,
                       const SubQuadtree* quadtree, std::vector<std::vector<int32_t>>& out) {
  out.resize(list.size());
  for (auto& v : out) v.clear();
  if (scheme != ProjectionScheme::Quadtree || !quadtree) {
    for (size_t k = 0; k < list.size(); ++k) faces_for_tile(faces, tiles[size_t(list[k])], out[k]);
    return;
  }
  const SubQuadtree sub = restrict_quadtree(*quadtree, list);
  if (sub.nodes.empty()) return;
  std::vector<int> slot(tiles.size(), -1);  // tile index -> position in list
  for (size_t k = 0; k < list.size(); ++k) slot[size_t(list[k])] = int(k);
  std::vector<int> stack;
  for (size_t i = 0; i < faces.size(); ++i) {
    const auto& b = faces.box[i];
    stack.assign(1, 0);
    while (!stack.empty()) {
      const auto& n = sub.nodes[size_t(stack.back())];
      stack.pop_back();
      if (!n.rect.intersects(b[0], b[1], b[2], b[3])) continue;  // prune the whole branch
      if (n.tile >= 0) out[size_t(slot[size_t(n.tile)])].push_back(int32_t(i));
      for (int k = 3; k >= 0; --k)
        if (n.child[k] >= 0) stack.push_back(n.child[k]);
    }
  }
}

int64_t entry_budget(int devices, bool double_precision) {
  const uint64_t available = available_memory().bytes / 2;
  const uint64_t per_device =
      available / uint64_t(std::max(1, devices)) / uint64_t(entry_bytes(double_precision));
  return int64_t(std::clamp<uint64_t>(per_device, uint64_t(1) << 16, uint64_t(INT32_MAX)));
}

template <class Real>
void project_faces(const TetMesh& mesh, const std::vector<Real>& screen, const VisibleFaces& faces,
                   const int32_t* candidates, size_t count, const Tile& region, int height,
                   EntryLists<Real>& out, int64_t max_entries) {
  using Km = KernelMath<Real>;
  const int w = region.x1 - region.x0;
  const size_t npix = size_t(region.pixels());
  out.region = region;
  out.scratch_pixel.clear();
  out.scratch_code.clear();
  out.scratch_depth.clear();
  const PrayTet* tets = mesh.tets.data();
  const Real* sv = screen.data();
  for (size_t c = 0; c < count; ++c) {
    const size_t i = size_t(candidates[c]);
    const auto& b = faces.box[i];
    const int x0 = std::max(b[0], region.x0), x1 = std::min(b[2], region.x1 - 1);
    const int y0 = std::max(b[1], region.y0), y1 = std::min(b[3], region.y1 - 1);
    Real fx[3], fy[3];
    Km::face_screen(tets, sv, faces.code[i], fx, fy);
    for (int row = y0; row <= y1; ++row) {
      const Real py = Real(height - row) - Real(0.5);
      int c0 = 0, c1 = -1;
      if (!Km::row_span(fx, fy, py, &c0, &c1)) continue;
      for (int col = std::max(x0, c0); col <= std::min(x1, c1); ++col) {
        const Real px = Real(col) + Real(0.5);
        typename Km::Ray ray;
        if (!Km::enter(&ray, tets, sv, faces.code[i], px, py)) continue;
        if (int64_t(out.scratch_pixel.size()) >= max_entries)
          throw EntryBudgetExceeded(region, max_entries);
        out.scratch_pixel.push_back((row - region.y0) * w + (col - region.x0));
        out.scratch_code.push_back(faces.code[i]);
        out.scratch_depth.push_back(ray.z_in);
      }
    }
  }
  // Counting sort by pixel, then each pixel's short list near to far.
  out.offset.assign(npix + 1, 0);
  for (const int32_t p : out.scratch_pixel) ++out.offset[size_t(p) + 1];
  std::partial_sum(out.offset.begin(), out.offset.end(), out.offset.begin());
  const size_t n = out.scratch_pixel.size();
  out.face.resize(n);
  out.depth.resize(n);
  std::vector<int32_t>& cursor = out.scratch_pixel;  // reused in place below
  {
    std::vector<int64_t> fill(out.offset.begin(), out.offset.end() - 1);
    for (size_t e = 0; e < n; ++e) {
      const size_t at = size_t(fill[size_t(cursor[e])]++);
      out.face[at] = out.scratch_code[e];
      out.depth[at] = out.scratch_depth[e];
    }
  }
  for (size_t p = 0; p < npix; ++p) {
    const int64_t begin = out.offset[p], end = out.offset[p + 1];
    for (int64_t a = begin + 1; a < end; ++a) {
      const Real d = out.depth[size_t(a)];
      const int32_t f = out.face[size_t(a)];
      int64_t b = a - 1;
      while (b >= begin &&
             (out.depth[size_t(b)] < d || (out.depth[size_t(b)] == d && out.face[size_t(b)] > f))) {
        out.depth[size_t(b) + 1] = out.depth[size_t(b)];
        out.face[size_t(b) + 1] = out.face[size_t(b)];
        --b;
      }
      out.depth[size_t(b + 1)] = d;
      out.face[size_t(b + 1)] = f;
    }
  }
}

template <class Real>
void prepare_frame_geometry(const FrameContext& ctx, std::vector<Real>& screen,
                            FrameGeometry<Real>& g) {
  const TetMesh& mesh = *ctx.mesh;
  const int width = ctx.camera.width, height = ctx.camera.height;
  auto t0 = Clock::now();
  screen_vertices(mesh, ctx.camera, screen);
  g.rotation_ms = ms_since(t0);
  t0 = Clock::now();
  g.faces = find_visible_faces(mesh, screen, width, height);
  g.project_all = ctx.projection == ProjectionScheme::All;
  if (g.project_all) {  // every visible face over the whole screen, once
    std::vector<int32_t> every(g.faces.size());
    for (size_t i = 0; i < every.size(); ++i) every[i] = int32_t(i);
    const bool dp = ctx.precision == Precision::Double;
    const int64_t budget = entry_budget(1, dp);
    try {
      project_faces(mesh, screen, g.faces, every.data(), every.size(), Tile{0, 0, width, height},
                    height, g.whole, budget);
    } catch (const EntryBudgetExceeded&) {
      throw InputError("--projection all: the frame's entry lists need more than " +
                       std::to_string(budget) + " entries (" +
                       format_bytes(uint64_t(budget) * uint64_t(entry_bytes(dp))) +
                       ", half the memory available); --projection quadtree renders it tile by "
                       "tile");
    }
  }
  g.projection_ms = ms_since(t0);
}

void entry_depths(const TetMesh& mesh, const Camera& camera, const std::vector<int32_t>& entry,
                  std::vector<float>& depth, const std::vector<int32_t>* last_entry,
                  std::vector<float>* last_depth) {
  const int width = camera.width, height = camera.height;
  constexpr float kNone = std::numeric_limits<float>::quiet_NaN();
  depth.assign(entry.size(), kNone);
  const bool last = last_entry && last_depth && last_entry->size() == entry.size();
  if (last) last_depth->assign(entry.size(), kNone);
  std::vector<double> sv;
  screen_vertices(mesh, camera, sv);
  // The depth of face `code`'s plane at the pixel centre (col, row).
  const auto face_depth = [&](int32_t code, int col, int row) {
    double x[3], y[3], z[3];
    screen_face(mesh, sv, code, x, y, z);
    const PlaneDepth d = plane_depth(x, y, z, camera.pixel_x(col), camera.pixel_y(row));
    return float(d.edge_on ? (z[0] + z[1] + z[2]) / 3 : d.depth);
  };
  const auto known = [&mesh](int32_t code) {
    return code >= 0 && size_t(code >> 2) < mesh.tets.size();
  };
  const size_t workers = height >= 256 ? 4 : 1;
  run_on_threads(workers, [&](size_t w) {
    for (int row = int(w); row < height; row += int(workers))
      for (int col = 0; col < width; ++col) {
        const size_t i = size_t(row) * size_t(width) + size_t(col);
        const int32_t code = entry[i];
        if (!known(code)) continue;
        depth[i] = face_depth(code, col, row);
        if (last && (*last_entry)[i] != code && known((*last_entry)[i]))
          (*last_depth)[i] = face_depth((*last_entry)[i], col, row);
      }
  });
}

namespace {

// The depth at the pixel centre (px, py) of the plane through a face's
// screen corners (x, y, z), or NaN when the centre is outside the triangle
// (its edges included) or the face is edge-on.
double depth_inside(const double* x, const double* y, const double* z, double px, double py) {
  const PlaneDepth d = plane_depth(x, y, z, px, py);
  return d.inside ? d.depth : std::numeric_limits<double>::quiet_NaN();
}

// For each newly seen pixel of `seen` (visible_pixels), the world length
// its ray will walk before it first leaves the mesh: from the nearest face
// facing the eye to the nearest face turned away behind it; for a pixel of
// the silhouette's inner edge, to the farthest face turned away (a bound on
// what it walks, gaps included); NaN elsewhere and where no face is behind.
// Only those pixels are rasterised.
void newly_seen_paths(const TetMesh& mesh, const std::vector<float>& screen, const Camera& camera,
                      const VisibleFaces& facing_faces, const VisibleFaces& away_faces,
                      const std::vector<uint8_t>& seen, std::vector<float>& path) {
  const int width = camera.width, height = camera.height;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  path.assign(size_t(width) * size_t(height), std::numeric_limits<float>::quiet_NaN());
  // Rays travel towards -z: the entry is the largest depth of a facing
  // face, the first exit the largest of a turned-away face below it, the
  // last exit the smallest.  Kept for the wanted pixels only, a row's in
  // column order.
  struct Wanted {
    int32_t col;
    double entry, first, last;
  };
  std::vector<std::vector<Wanted>> rows(static_cast<size_t>(height));
  bool any = false;
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c)
      if (seen[size_t(r) * size_t(width) + size_t(c)] & (kPixelNewlySeen | kPixelEdge)) {
        rows[size_t(r)].push_back({c, nan, nan, nan});
        any = true;
      }
  if (!any) return;
  for (const bool facing : {true, false})
    for (size_t f = 0; f < (facing ? facing_faces : away_faces).size(); ++f) {
      const VisibleFaces& list = facing ? facing_faces : away_faces;
      const std::array<int32_t, 4>& box = list.box[f];
      double x[3], y[3], z[3];
      screen_face(mesh, screen, list.code[f], x, y, z);
      for (int r = box[1]; r <= box[3]; ++r) {
        std::vector<Wanted>& row = rows[size_t(r)];
        auto it = std::lower_bound(row.begin(), row.end(), box[0],
                                   [](const Wanted& p, int32_t c) { return p.col < c; });
        for (; it != row.end() && it->col <= box[2]; ++it) {
          const double d = depth_inside(x, y, z, camera.pixel_x(it->col), camera.pixel_y(r));
          if (std::isnan(d)) continue;
          if (facing && !(d <= it->entry)) it->entry = d;
          if (!facing && d < it->entry && !(d <= it->first)) it->first = d;
          if (!facing && d < it->entry && !(d >= it->last)) it->last = d;
        }
      }
    }
  for (int r = 0; r < height; ++r)
    for (const Wanted& p : rows[size_t(r)]) {
      const size_t i = size_t(r) * size_t(width) + size_t(p.col);
      const double exit = (seen[i] & kPixelNewlySeen) ? p.first : p.last;
      if (std::isnan(p.entry) || std::isnan(exit)) continue;
      const double x = camera.pixel_x(p.col), y = camera.pixel_y(r);
      path[i] =
          float(glm::length(camera.from_screen(x, y, p.entry) - camera.from_screen(x, y, exit)));
    }
}

}  // namespace

void visible_pixels(const TetMesh& mesh, const Camera& last, const Camera& camera,
                    std::vector<uint8_t>& seen, std::vector<float>* fresh_path) {
  using Km = KernelMath<float>;
  const int width = camera.width, height = camera.height;
  seen.assign(size_t(width) * size_t(height), 0);
  std::vector<float> before, now;
  screen_vertices(mesh, last, before);
  screen_vertices(mesh, camera, now);
  // The faces the rays may enter by, and of those the ones `last` saw
  // edge-on or from behind; a pixel is covered where its ray enters by one
  // (pray_ray_enter, the projection's own test: its ties as the frame's).
  // (find_visible_faces' test, without its sort by depth)
  VisibleFaces faces, away;  // facing the eye (or edge-on), and turned away
  std::vector<uint8_t> fresh;
  for (const int32_t code : mesh.external_faces) {
    double x[3], y[3], z[3];
    std::array<int32_t, 4> box;
    const int side = screen_face(mesh, now, code, x, y, z);
    if (!std::isfinite(x[0] + x[1] + x[2] + y[0] + y[1] + y[2] + z[0] + z[1] + z[2]) ||
        !pixel_box(x, y, width, height, box))
      continue;
    VisibleFaces& list = side < 0 ? away : faces;
    list.code.push_back(code);
    list.box.push_back(box);
    if (side >= 0) fresh.push_back(screen_face(mesh, before, code, x, y, z) <= 0);
  }
  const PrayTet* tets = mesh.tets.data();
  const size_t parts = height >= 256 ? 4 : 1;
  run_on_threads(parts, [&](size_t part) {
    const int r0 = int(size_t(height) * part / parts),
              r1 = int(size_t(height) * (part + 1) / parts);
    for (size_t i = 0; i < faces.code.size(); ++i) {
      const auto& b = faces.box[i];
      const uint8_t bits = fresh[i] ? kPixelCovered | kPixelNewlySeen : kPixelCovered;
      float fx[3], fy[3];
      Km::face_screen(tets, now.data(), faces.code[i], fx, fy);
      // seen nearly edge-on: every centre is a tie for the entry test
      const float area = (fx[1] - fx[0]) * (fy[2] - fy[0]) - (fx[2] - fx[0]) * (fy[1] - fy[0]);
      const bool edge_on = !(std::fabs(area) > 1e-3f);
      for (int row = std::max(b[1], r0); row <= std::min(b[3], r1 - 1); ++row) {
        const float py = float(height - row) - 0.5f;
        int c0 = 0, c1 = -1;
        if (!Km::row_span(fx, fy, py, &c0, &c1)) continue;
        // The span's inner columns lie a pixel inside its widened bounds,
        // clear of every sloped edge; its ends, and a row along a level
        // edge, are left to the entry test (its ties).
        bool ties = edge_on;
        for (int k = 0; k < 3; ++k)
          ties = ties || (fy[k] == fy[(k + 1) % 3] && std::fabs(py - fy[k]) < 1e-3f);
        uint8_t* line = &seen[size_t(row) * size_t(width)];
        for (int col = std::max(b[0], c0); col <= std::min(b[2], c1); ++col) {
          typename Km::Ray ray;
          if ((!ties && col > c0 && col < c1) ||
              Km::enter(&ray, tets, now.data(), faces.code[i], float(col) + 0.5f, py))
            line[col] |= bits;
        }
      }
    }
  });
  // the silhouette's inner edge: covered, beside a pixel that is not
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c) {
      const size_t i = size_t(r) * size_t(width) + size_t(c);
      if (!(seen[i] & kPixelCovered)) continue;
      const auto out = [&](size_t j) { return !(seen[j] & kPixelCovered); };
      if ((c > 0 && out(i - 1)) || (c + 1 < width && out(i + 1)) ||
          (r > 0 && out(i - size_t(width))) || (r + 1 < height && out(i + size_t(width))))
        seen[i] |= kPixelEdge;
    }
  if (fresh_path) newly_seen_paths(mesh, now, camera, faces, away, seen, *fresh_path);
}

template void prepare_frame_geometry<float>(const FrameContext&, std::vector<float>&,
                                            FrameGeometry<float>&);
template void prepare_frame_geometry<double>(const FrameContext&, std::vector<double>&,
                                             FrameGeometry<double>&);
template VisibleFaces find_visible_faces<float>(const TetMesh&, const std::vector<float>&, int,
                                                int);
template VisibleFaces find_visible_faces<double>(const TetMesh&, const std::vector<double>&, int,
                                                 int);
template void project_faces<float>(const TetMesh&, const std::vector<float>&, const VisibleFaces&,
                                   const int32_t*, size_t, const Tile&, int, EntryLists<float>&,
                                   int64_t);
template void project_faces<double>(const TetMesh&, const std::vector<double>&, const VisibleFaces&,
                                    const int32_t*, size_t, const Tile&, int, EntryLists<double>&,
                                    int64_t);

}  // namespace pray
