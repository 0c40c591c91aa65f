#include "plan/estimate_warp.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "util/parallel.h"

namespace pray {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A cell is covered where the rays landing on it weigh this much or more
// (a ray's bilinear weights sum to 1: a face turning towards the eye spreads
// its rays apart, a silhouette's fringe gets fractions).
constexpr double kCoveredRays = 0.25;
// Stopped rays spread apart by a zoom leave gaps of up to this many cells
// between the cells they cover, bridged along rows, then columns.
constexpr int kGapCells = 4;
// How far a cell that only a newly seen face covers looks for a value: this
// many pixels along its row (else its column), and at least 4 cells.
constexpr int kReachPixels = 64;

// ---------------------------------------------------------------------------
// Pass 1: the map from a point of the last frame's screen to the new screen.
class PointCarrier {
 public:
  PointCarrier(const Camera& from, const Camera& to) : from_(from), to_(to) {
    // parallel to parallel, screen (x, y, z) of `from` -> screen of `to` is
    // affine: q = o + x ex + y ey + z ez
    o_ = to.to_screen(from.from_screen(0, 0, 0));
    ex_ = to.to_screen(from.from_screen(1, 0, 0)) - o_;
    ey_ = to.to_screen(from.from_screen(0, 1, 0)) - o_;
    ez_ = to.to_screen(from.from_screen(0, 0, 1)) - o_;
    projective_ = from.perspective || to.perspective;
  }
  // The new screen's (x, y) of the point `along` world units past the entry
  // (screen depth `entry`) of the ray through (x, y) of the last screen; NaN
  // behind a perspective eye.  A perspective camera on either side makes the
  // map projective: the point is carried through the world, along the ray
  // from `from`'s eye (or its view direction) through (x, y).
  glm::dvec2 at(double x, double y, double entry, double along) const {
    if (!projective_) {
      const glm::dvec3 q = o_ + x * ex_ + y * ey_ + (entry - along) * ez_;
      return {q.x, q.y};
    }
    const glm::dvec3 on = from_.from_screen(x, y, entry);
    const glm::dvec3 ahead =
        from_.perspective ? on - from_.center : from_.from_screen(x, y, entry - 1.0) - on;
    const glm::dvec3 q = to_.to_screen(on + ahead * (along / glm::length(ahead)));
    if (to_.perspective && !(q.z > 0)) return {kNaN, kNaN};
    return {q.x, q.y};
  }

 private:
  const Camera &from_, &to_;
  glm::dvec3 o_, ex_, ey_, ez_;
  bool projective_ = false;
};

// A bundle of one cell's rays of one kind as its mean ray: screen position,
// entry depth, path (world units), the last span's, its cost and ray count.
struct MeanRay {
  double x = 0, y = 0, entry = 0, path = 0, before = 0, last_entry = 0, cost = 0, rays = 0;
};

MeanRay mean_ray(const CellFrame& f, size_t cell, const RayBundle& b) {
  const Tile r = f.grid().rect(cell);
  const double n = double(b.rays);
  MeanRay m;
  m.rays = n;
  m.cost = double(b.cost) * f.cost_unit();
  m.x = f.camera().pixel_x(r.x0) + double(b.cols) / n;
  m.y = f.camera().pixel_y(r.y0) - double(b.rows) / n;
  m.entry = double(b.depth) * f.depth_unit() / n;
  m.path = double(b.path) * f.length_unit() / n;
  m.before = double(b.before) * f.length_unit() / n;
  m.last_entry = double(b.last_depth) * f.depth_unit() / n;
  return m;
}

// ---------------------------------------------------------------------------
// Pass 2: the bundles splatted onto the new grid.
struct WarpRasters {
  std::vector<double> mass;          // cost of the rays that ran to their end
  std::vector<double> density;       // rays landing (every ray once, at its path's middle)
  std::vector<double> stopped;       // cost of the rays the cut-off stopped
  std::vector<double> stopped_path;  // and their walked paths
  void assign(size_t cells) {
    for (auto* v : {&mass, &density, &stopped, &stopped_path}) v->assign(cells, 0.0);
  }
  void add(const WarpRasters& o) {
    for (size_t i = 0; i < mass.size(); ++i) {
      mass[i] += o.mass[i], density[i] += o.density[i];
      stopped[i] += o.stopped[i], stopped_path[i] += o.stopped_path[i];
    }
  }
};

// Splats `share` bilinearly onto the four cell centres of `grid` nearest the
// screen point q (NaN: nowhere).
void splat(const CellGrid& grid, std::vector<double>& dst, const glm::dvec2& q, double share) {
  const int w = grid.cols(), h = grid.rows();
  const double fc = q.x / grid.side - 0.5, fr = (grid.height - q.y) / grid.side - 0.5;
  if (!(fc > -1.0 && fr > -1.0 && fc < double(w) && fr < double(h))) return;
  const int c0 = int(std::floor(fc)), r0 = int(std::floor(fr));
  const double tx = fc - c0, ty = fr - r0;
  const auto put = [&](int c, int r, double weight) {
    if (c >= 0 && c < w && r >= 0 && r < h)
      dst[size_t(r) * size_t(w) + size_t(c)] += share * weight;
  };
  put(c0, r0, (1 - tx) * (1 - ty));
  put(c0 + 1, r0, tx * (1 - ty));
  put(c0, r0 + 1, (1 - tx) * ty);
  put(c0 + 1, r0 + 1, tx * ty);
}

// `k` points along the span of `length` from depth `entry` of ray m, each
// `share` of its cost.
void spread_span(const PointCarrier& carry, const CellGrid& grid, const MeanRay& m, double entry,
                 double length, int k, double share, std::vector<double>& mass) {
  for (int j = 0; j < k; ++j)
    splat(grid, mass, carry.at(m.x, m.y, entry, (j + 0.5) * length / k), share);
}

// How many points a side a cell's rays are carried from: as many as the new
// grid has cells over one old cell's width (a zoom spreads a cell's rays
// over several cells), 1 to 4.
int footprint(const CellFrame& last, const Camera& to, const CellGrid& to_grid) {
  const double old_cell = last.grid().side / std::max(1e-9, last.camera().pixels_per_unit());
  const double new_cell = to_grid.side / std::max(1e-9, to.pixels_per_unit());
  return std::clamp(int(std::ceil(old_cell / new_cell - 1e-9)), 1, 4);
}

void splat_bundles(const CellFrame& last, const PointCarrier& carry, const CellGrid& to_grid,
                   int sub_points, int spread, size_t bands, std::vector<WarpRasters>& part) {
  const int k = std::max(1, sub_points);
  const double side = last.grid().side;
  const int rows = last.grid().rows(), cols = last.grid().cols();
  part.resize(bands);
  run_on_threads(bands, [&](size_t band) {
    WarpRasters& r = part[band];
    r.assign(to_grid.count());
    const int r0 = int(size_t(rows) * band / bands), r1 = int(size_t(rows) * (band + 1) / bands);
    for (size_t cell = size_t(r0) * size_t(cols); cell < size_t(r1) * size_t(cols); ++cell)
      for (int kind = 0; kind < kRayKinds; ++kind) {
        const RayBundle& b = last.cells()[cell][size_t(kind)];
        if (b.rays == 0) continue;
        const MeanRay whole = mean_ray(last, cell, b);
        for (int sy = 0; sy < spread; ++sy)
          for (int sx = 0; sx < spread; ++sx) {
            // the cell's rays as spread x spread points about their mean, each a share
            MeanRay m = whole;
            const double share = 1.0 / (spread * spread);
            m.x += ((sx + 0.5) / spread - 0.5) * side;
            m.y += ((sy + 0.5) / spread - 0.5) * side;
            m.rays *= share, m.cost *= share;
            const glm::dvec2 middle = carry.at(m.x, m.y, m.entry, 0.5 * m.path);
            splat(to_grid, r.density, middle, m.rays);
            if (RayKind(kind) == RayKind::Stopped) {
              // A ray stopped by the opacity cut-off costs what its first few
              // units of opacity cost, whatever the ray count there: its cost
              // moves as a value (per ray), not as mass.
              splat(to_grid, r.stopped, middle, m.cost);
              splat(to_grid, r.stopped_path, middle, m.rays * m.path);
              continue;
            }
            // Two spans: the first `before` long from the entry, the last from
            // the last entry; the points shared by their lengths, one each at least.
            if (RayKind(kind) == RayKind::TwoSpans && k > 1 && m.before > 0 && m.before < m.path) {
              const int first = std::clamp(int(std::lround(k * m.before / m.path)), 1, k - 1);
              spread_span(carry, to_grid, m, m.entry, m.before, first,
                          m.cost * m.before / m.path / first, r.mass);
              spread_span(carry, to_grid, m, m.last_entry, m.path - m.before, k - first,
                          m.cost * (m.path - m.before) / m.path / (k - first), r.mass);
            } else {
              spread_span(carry, to_grid, m, m.entry, m.path, k, m.cost / k, r.mass);
            }
          }
      }
  });
  for (size_t band = 1; band < bands; ++band) part[0].add(part[band]);
}

// ---------------------------------------------------------------------------
// Pass 3: the stopped rays' cost per landing ray, where rays cover a cell.
struct StoppedValues {
  std::vector<double> value;   // cost per ray where covered, else the stopped mass
  std::vector<double> walked;  // walked path per ray where covered
  std::vector<char> covered;
};

StoppedValues stopped_values(const WarpRasters& r) {
  StoppedValues s;
  const size_t n = r.density.size();
  s.value.resize(n), s.walked.assign(n, 0.0), s.covered.resize(n);
  for (size_t i = 0; i < n; ++i) {
    s.covered[i] = r.density[i] >= kCoveredRays;
    s.value[i] = s.covered[i] ? r.stopped[i] / r.density[i] : r.stopped[i];
    if (s.covered[i]) s.walked[i] = r.stopped_path[i] / r.density[i];
  }
  return s;
}

// ---------------------------------------------------------------------------
// Pass 4: an uncovered cell with covered cells on both sides within
// kGapCells along its row takes the value interpolated between the nearest
// two; then along columns, between cells covered or so filled.  NaN elsewhere.
std::vector<double> bridge_gaps(const StoppedValues& s, const CellGrid& grid) {
  const int w = grid.cols(), h = grid.rows();
  std::vector<double> fill(size_t(w) * size_t(h), kNaN);
  const auto bridge = [&](int n, const auto& at, const auto& known) {
    int last = -1;
    double last_value = 0;
    for (int k = 0; k < n; ++k) {
      const size_t i = at(k);
      if (!known(i)) continue;
      const double v = s.covered[i] ? s.value[i] : fill[i];
      if (last >= 0 && k - last > 1 && k - last - 1 <= kGapCells)
        for (int g = last + 1; g < k; ++g)
          fill[at(g)] = last_value + (v - last_value) * double(g - last) / double(k - last);
      last = k, last_value = v;
    }
  };
  for (int r = 0; r < h; ++r)
    bridge(
        w, [&](int c) { return size_t(r) * size_t(w) + size_t(c); },
        [&](size_t i) { return bool(s.covered[i]); });
  for (int c = 0; c < w; ++c)
    bridge(
        h, [&](int r) { return size_t(r) * size_t(w) + size_t(c); },
        [&](size_t i) { return s.covered[i] || !std::isnan(fill[i]); });
  return fill;
}

// ---------------------------------------------------------------------------
// Pass 5: cells that only newly seen faces cover and where no stopped ray
// landed: a ray there that the cut-off will stop costs what its neighbours'
// stopped rays cost (matter behind a new face was crossed by others, as
// mass).  The value of the nearest covered cell along the row that is not
// mostly newly seen (the mean of both sides at equal distance), else along
// the column; less where the new rays have less to walk than the
// neighbour's walked, in their ratio.  NaN elsewhere.
std::vector<double> newly_seen_values(const StoppedValues& s, const CellVisibility& v) {
  const CellGrid& grid = v.grid;
  const int w = grid.cols(), h = grid.rows();
  const int reach = std::max(4, kReachPixels / std::max(1, grid.side));
  std::vector<double> seen(size_t(w) * size_t(h), kNaN);
  const auto source = [&](size_t j) {
    return s.covered[j] && v.newly_seen[j] < 0.5f * v.covered[j];
  };
  const auto wanted = [&](size_t i) { return v.newly_seen[i] > 0 && !s.covered[i]; };
  const auto from = [&](size_t i, size_t j) {
    const double p = v.fresh_path[i];
    return s.walked[j] > 0 && p < s.walked[j] ? s.value[j] * p / s.walked[j] : s.value[j];
  };
  const auto nearest = [&](int n, int k, const auto& at) {
    int before = -1, after = -1;
    for (int d = 1; d <= reach && before < 0 && after < 0; ++d) {
      if (k - d >= 0 && source(at(k - d))) before = k - d;
      if (k + d < n && source(at(k + d))) after = k + d;
    }
    const size_t i = at(k);
    if (before >= 0 && after >= 0) return 0.5 * (from(i, at(before)) + from(i, at(after)));
    if (before >= 0) return from(i, at(before));
    if (after >= 0) return from(i, at(after));
    return kNaN;
  };
  for (int r = 0; r < h; ++r) {
    const auto at = [&](int c) { return size_t(r) * size_t(w) + size_t(c); };
    for (int c = 0; c < w; ++c)
      if (wanted(at(c))) seen[at(c)] = nearest(w, c, at);
  }
  for (int c = 0; c < w; ++c) {
    const auto at = [&](int r) { return size_t(r) * size_t(w) + size_t(c); };
    for (int r = 0; r < h; ++r)
      if (wanted(at(r)) && std::isnan(seen[at(r)])) seen[at(r)] = nearest(h, r, at);
  }
  return seen;
}

// ---------------------------------------------------------------------------
// Pass 6: a cell's estimate: the mass (none where no ray will enter), plus
// the stopped rays' value for each pixel the new camera covers.
void combine(const WarpRasters& r, const StoppedValues& s, const std::vector<double>& gap,
             const std::vector<double>& seen, const CellVisibility* v, const CellGrid& grid,
             bool any_stopped, std::vector<double>& out) {
  const size_t n = grid.count();
  out.resize(n);
  for (size_t i = 0; i < n; ++i) {
    if (v && !(v->covered[i] > 0)) {  // the fringe of a silhouette that the splat reached
      out[i] = 0;
      continue;
    }
    out[i] = r.mass[i];
    if (!any_stopped) continue;
    const double rays = v ? double(v->covered[i]) : double(grid.rect(i).pixels());
    const bool filled = !seen.empty() && !std::isnan(seen[i]);
    if (s.covered[i])
      out[i] += s.value[i] * rays;
    else if (filled)
      out[i] += std::max(seen[i], std::isnan(gap[i]) ? 0.0 : gap[i]) * rays;
    else if (!std::isnan(gap[i]))
      out[i] += gap[i] * rays;
    else
      out[i] += s.value[i];
  }
}

}  // namespace

void warp_cells(const CellFrame& last, const Camera& to, const CellGrid& to_grid, int sub_points,
                const CellVisibility* visible, std::vector<double>& out) {
  if (visible && visible->grid != to_grid) visible = nullptr;
  const PointCarrier carry(last.camera(), to);
  // Bands of source rows, each splatting into rasters of its own, summed in
  // band order: the result depends on the band count, fixed here, not on
  // how many threads run them.
  const size_t bands = last.grid().rows() >= 64 ? 4 : 1;
  std::vector<WarpRasters> part;
  splat_bundles(last, carry, to_grid, sub_points, footprint(last, to, to_grid), bands, part);
  const WarpRasters& rasters = part[0];
  bool any_stopped = false;
  for (const CellRays& c : last.cells())
    any_stopped = any_stopped || c[size_t(RayKind::Stopped)].rays > 0;
  if (!any_stopped) {
    combine(rasters, {}, {}, {}, visible, to_grid, false, out);
    return;
  }
  const StoppedValues s = stopped_values(rasters);
  const std::vector<double> gap = bridge_gaps(s, to_grid);
  const std::vector<double> seen = visible ? newly_seen_values(s, *visible) : std::vector<double>{};
  combine(rasters, s, gap, seen, visible, to_grid, true, out);
}

}  // namespace pray
