#include "render/projection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <thread>

#include "screen/face_geometry.h"
#include "tiling/quadtree.h"
#include "util/error.h"
#include "util/kernel_math.h"
#include "util/memory.h"
#include "util/parallel.h"
#include "util/timer.h"

namespace pray {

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
