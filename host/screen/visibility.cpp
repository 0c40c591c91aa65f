#include "screen/visibility.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "screen/face_geometry.h"
#include "util/parallel.h"

namespace pray {
namespace {

constexpr uint8_t kCovered = 1, kNewlySeen = 2;

// The sample points of one axis: pixel indices, kSamplesPerCellSide (at
// most the side) a cell, evenly spread inside it, within the image.
std::vector<int> sample_pixels(int pixels, int side) {
  const int k = std::max(1, std::min(side / 2, kSamplesPerCellSide));
  std::vector<int> at;
  for (int cell = 0; cell * side < pixels; ++cell)
    for (int j = 0; j < k; ++j) {
      const int p = cell * side + (2 * j + 1) * side / (2 * k);
      if (p < pixels) at.push_back(p);
    }
  return at;
}

// The faces a ray may enter by (facing the eye or edge-on), with whether
// `last` saw each edge-on or from behind, and the faces turned away.
struct FacesOnScreen {
  struct Face {
    int32_t code;
    std::array<int32_t, 4> box;
    double x[3], y[3], z[3];
    bool fresh;
  };
  std::vector<Face> facing, away;
};

FacesOnScreen classify_faces(const TetMesh& mesh, const Camera& last, const Camera& camera) {
  std::vector<double> before, now;
  screen_vertices(mesh, last, before);
  screen_vertices(mesh, camera, now);
  FacesOnScreen out;
  for (const int32_t code : mesh.external_faces) {
    FacesOnScreen::Face f;
    f.code = code;
    const int side = screen_face(mesh, now, code, f.x, f.y, f.z);
    if (!std::isfinite(f.x[0] + f.x[1] + f.x[2] + f.y[0] + f.y[1] + f.y[2] + f.z[0] + f.z[1] +
                       f.z[2]) ||
        !pixel_box(f.x, f.y, camera.width, camera.height, f.box))
      continue;
    double x[3], y[3], z[3];
    // an edge-on face covers no pixel centre inside it: the faces beside it decide
    if (side == 0) continue;
    f.fresh = side > 0 && screen_face(mesh, before, code, x, y, z) <= 0;
    (side < 0 ? out.away : out.facing).push_back(f);
  }
  return out;
}

// The sample indices [first, last) of sorted `at` within the pixels [lo, hi].
std::pair<size_t, size_t> samples_within(const std::vector<int>& at, int lo, int hi) {
  const auto a = std::lower_bound(at.begin(), at.end(), lo);
  const auto b = std::upper_bound(a, at.end(), hi);
  return {size_t(a - at.begin()), size_t(b - at.begin())};
}

// The x interval [lo, hi] of a screen triangle on the line y = py (edges
// included); false when the line misses it.
bool row_interval(const double* x, const double* y, double py, double& lo, double& hi) {
  lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int k = 0; k < 3; ++k) {
    const double xa = x[k], ya = y[k], xb = x[(k + 1) % 3], yb = y[(k + 1) % 3];
    if (ya == yb) {
      if (ya == py) lo = std::min({lo, xa, xb}), hi = std::max({hi, xa, xb});
      continue;
    }
    if ((ya - py) * (yb - py) > 0) continue;
    const double at = xa + (py - ya) * (xb - xa) / (yb - ya);
    lo = std::min(lo, at), hi = std::max(hi, at);
  }
  return lo <= hi;
}

// Marks each sample point (row-major over rows x cols) that a facing face
// covers (its centre inside or on an edge), and newly seen where the face is.
void cover_samples(const FacesOnScreen& faces, const Camera& camera, const std::vector<int>& cols,
                   const std::vector<int>& rows, size_t threads, std::vector<uint8_t>& flags) {
  flags.assign(cols.size() * rows.size(), 0);
  run_on_threads(threads, [&](size_t band) {
    const size_t r0 = rows.size() * band / threads, r1 = rows.size() * (band + 1) / threads;
    if (r0 == r1) return;
    for (const auto& f : faces.facing) {
      const auto [a, b] =
          samples_within(rows, std::max(f.box[1], rows[r0]), std::min(f.box[3], rows[r1 - 1]));
      if (a == b) continue;
      const uint8_t bits = f.fresh ? kCovered | kNewlySeen : kCovered;
      for (size_t r = a; r < b; ++r) {
        double lo = 0, hi = 0;
        if (!row_interval(f.x, f.y, camera.pixel_y(rows[r]), lo, hi)) continue;
        // pixel centres col + 0.5 in [lo, hi]
        const auto [c0, c1] = samples_within(cols, std::max(f.box[0], int(std::ceil(lo - 0.5))),
                                             std::min(f.box[2], int(std::floor(hi - 0.5))));
        for (size_t c = c0; c < c1; ++c) flags[r * cols.size() + c] |= bits;
      }
    }
  });
}

// For each newly seen sample, the world length its ray walks before it
// first leaves the mesh: from the nearest facing face to the nearest face
// turned away behind it (rays travel towards -z); NaN elsewhere.
void fresh_paths(const FacesOnScreen& faces, const Camera& camera, const std::vector<int>& cols,
                 const std::vector<int>& rows, const std::vector<uint8_t>& flags, size_t threads,
                 std::vector<float>& path) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  path.assign(flags.size(), std::numeric_limits<float>::quiet_NaN());
  run_on_threads(threads, [&](size_t band) {
    const size_t r0 = rows.size() * band / threads, r1 = rows.size() * (band + 1) / threads;
    struct Wanted {
      size_t sample;
      double entry, exit;
    };
    std::vector<std::vector<Wanted>> wanted(r1 - r0);  // a row's samples in column order
    bool any = false;
    for (size_t r = r0; r < r1; ++r)
      for (size_t c = 0; c < cols.size(); ++c)
        if (flags[r * cols.size() + c] & kNewlySeen) {
          wanted[r - r0].push_back({r * cols.size() + c, nan, nan});
          any = true;
        }
    if (!any) return;
    for (const bool facing : {true, false})
      for (const auto& f : facing ? faces.facing : faces.away) {
        const auto [a, b] =
            samples_within(rows, std::max(f.box[1], rows[r0]), std::min(f.box[3], rows[r1 - 1]));
        for (size_t r = a; r < b; ++r) {
          const double py = camera.pixel_y(rows[r]);
          std::vector<Wanted>& line = wanted[r - r0];
          const auto first = std::lower_bound(
              line.begin(), line.end(), f.box[0],
              [&](const Wanted& w, int col) { return cols[w.sample % cols.size()] < col; });
          for (auto it = first; it != line.end(); ++it) {
            Wanted& w = *it;
            const int col = cols[w.sample % cols.size()];
            if (col > f.box[2]) break;
            const PlaneDepth d = plane_depth(f.x, f.y, f.z, camera.pixel_x(col), py);
            if (!d.inside) continue;
            if (facing && !(d.depth <= w.entry)) w.entry = d.depth;
            if (!facing && d.depth < w.entry && !(d.depth <= w.exit)) w.exit = d.depth;
          }
        }
      }
    for (size_t r = r0; r < r1; ++r)
      for (const Wanted& w : wanted[r - r0]) {
        if (std::isnan(w.entry) || std::isnan(w.exit)) continue;
        const double x = camera.pixel_x(cols[w.sample % cols.size()]), y = camera.pixel_y(rows[r]);
        path[w.sample] = float(
            glm::length(camera.from_screen(x, y, w.entry) - camera.from_screen(x, y, w.exit)));
      }
  });
}

}  // namespace

void visible_cells(const TetMesh& mesh, const Camera& last, const Camera& camera,
                   const CellGrid& grid, CellVisibility& out, int threads) {
  out.grid = grid;
  const size_t cells = grid.count();
  out.covered.assign(cells, 0.0f);
  out.newly_seen.assign(cells, 0.0f);
  out.fresh_path.assign(cells, std::numeric_limits<float>::quiet_NaN());
  out.pixels.assign(cells, 0.0f);
  const std::vector<int> cols = sample_pixels(grid.width, grid.side);
  const std::vector<int> rows = sample_pixels(grid.height, grid.side);
  const size_t bands = size_t(std::max(1, std::min(threads, int(rows.size()))));
  const FacesOnScreen faces = classify_faces(mesh, last, camera);
  std::vector<uint8_t> flags;
  cover_samples(faces, camera, cols, rows, bands, flags);
  std::vector<float> path;
  fresh_paths(faces, camera, cols, rows, flags, bands, path);
  // Samples to cells: each sample stands for the cell's pixels over its samples.
  std::vector<float> samples(cells, 0.0f), fresh(cells, 0.0f), walked(cells, 0.0f);
  for (size_t r = 0; r < rows.size(); ++r)
    for (size_t c = 0; c < cols.size(); ++c) {
      const size_t cell = grid.cell_of(cols[c], rows[r]), i = r * cols.size() + c;
      samples[cell] += 1;
      out.covered[cell] += (flags[i] & kCovered) != 0;
      out.newly_seen[cell] += (flags[i] & kNewlySeen) != 0;
      if (!std::isnan(path[i])) fresh[cell] += 1, walked[cell] += path[i];
    }
  for (size_t cell = 0; cell < cells; ++cell) {
    out.pixels[cell] = float(grid.rect(cell).pixels());
    const float per_sample = samples[cell] > 0 ? out.pixels[cell] / samples[cell] : 0.0f;
    out.covered[cell] *= per_sample;
    out.newly_seen[cell] *= per_sample;
    if (fresh[cell] > 0) out.fresh_path[cell] = walked[cell] / fresh[cell];
  }
}

}  // namespace pray
