// host/render/tile_worker.h — host-side rendering of tile lists on threads,
// shared by the cpu and reference backends (one thread per "device").
// Owns: the per-frame host pipeline around the shared kernels' maths: screen
// vertices, visible faces, projection per tile (or once for the whole
// screen), the per-pixel loop, and the counters.  The per-ray function is the
// backend's (the cpu backend calls pray_trace_ray, the reference its own
// quadrature loop).
#pragma once

#include <algorithm>
#include <array>
#include <string>
#include <thread>

#include "render/frame.h"
#include "render/projection.h"
#include "util/error.h"
#include "util/fault.h"
#include "util/kernel_math.h"
#include "util/parallel.h"
#include "util/timer.h"

namespace pray {

// What a ray function returns for one pixel.
template <class Real>
struct RayResult {
  Real r = 0, g = 0, b = 0, a = 0;
  Real path = 0;  // world length inside the mesh
  int steps = 0;
  unsigned status = 0;
  unsigned cheap_pieces = 0, exact_pieces = 0;
  Real error_bound = 0;       // the pixel's error bound (PrayAccum::err)
  int last_entry = 0;         // index of the ray's last entry in its list
  Real path_before_last = 0;  // world length walked before that entry
};

// One ray of a tile, for a backend that traces a batch at once: its sorted
// entry faces (count > 0) and its pixel centre.
template <class Real>
struct RayTask {
  const int32_t* entries = nullptr;
  int count = 0;
  Real px = 0, py = 0;
};

// The two halves of a region whose entry lists passed the budget, split
// across its longer side; a single pixel cannot be split, and is refused
// (InputError: the mesh re-enters that ray more often than memory allows).
inline std::array<Tile, 2> split_region(const Tile& r, int64_t budget) {
  const int w = r.x1 - r.x0, h = r.y1 - r.y0;
  if (w <= 1 && h <= 1)
    throw InputError("pixel (" + std::to_string(r.x0) + ", " + std::to_string(r.y0) +
                     "): its ray enters the mesh more than " + std::to_string(budget) +
                     " times, more entries than memory allows");
  if (w >= h) {
    const int mid = r.x0 + w / 2;
    return {Tile{r.x0, r.y0, mid, r.y1}, Tile{mid, r.y0, r.x1, r.y1}};
  }
  const int mid = r.y0 + h / 2;
  return {Tile{r.x0, r.y0, r.x1, mid}, Tile{r.x0, mid, r.x1, r.y1}};
}

// Long because it is one worker loop shared by the cpu and reference
// backends (tiles taken in turn, entries gathered, a batch traced, results
// written, regions split when their entries pass the budget), whose steps
// share the worker's buffers.
// trace_batch(const RayTask<Real>* rays, int n, RayResult<Real>* results):
// the rays of one tile that enter the mesh, in row order; the pixels that no
// face enters keep a default RayResult.
template <class Real, class TraceBatch>
void render_tile_batches_on_threads(const FrameContext& ctx, const std::vector<Tile>& tiles,
                                    const std::vector<std::vector<int>>& device_tiles,
                                    FrameBuffers& out, FrameCounters& counters,
                                    std::vector<Real>& screen, TraceBatch&& trace_batch) {
  const TetMesh& mesh = *ctx.mesh;
  const int width = ctx.camera.width, height = ctx.camera.height;

  FrameGeometry<Real> geometry;
  prepare_frame_geometry(ctx, screen, geometry);
  counters.rotation_ms = geometry.rotation_ms;
  const VisibleFaces& faces = geometry.faces;
  const EntryLists<Real>& whole = geometry.whole;
  const bool project_all = geometry.project_all;

  const size_t ndev = device_tiles.size();
  std::vector<DeviceReport> reports(ndev);
  std::vector<FrameCounters> partial(ndev);
  const int64_t budget =
      project_all ? kUnlimitedEntries : entry_budget(int(ndev), ctx.precision == Precision::Double);
  auto work = [&](size_t d) {
    EntryLists<Real> lists;
    std::vector<std::vector<int32_t>> candidates;
    std::vector<RayTask<Real>> rays;
    std::vector<RayResult<Real>> results;
    DeviceReport& rep = reports[d];
    rep.device = int(d);
    const auto start = Clock::now();
    double projection_ms = 0;
    if (!project_all) {  // faces-per-tile or faces-per-quadtree for all its tiles
      const auto p0 = Clock::now();
      device_candidates(faces, tiles, device_tiles[d], ctx.projection, ctx.quadtree, candidates);
      projection_ms += ms_since(p0);
    }
    // The pixels of `region` (a tile or part of one) from their entry lists.
    auto trace_region = [&](const Tile& region, const EntryLists<Real>& src) {
      const int sw = src.region.x1 - src.region.x0;
      rays.clear();
      for (int row = region.y0; row < region.y1; ++row) {
        const Real py = Real(height - row) - Real(0.5);
        for (int col = region.x0; col < region.x1; ++col) {
          const size_t local =
              size_t(row - src.region.y0) * size_t(sw) + size_t(col - src.region.x0);
          const int64_t begin = src.offset[local], end = src.offset[local + 1];
          if (end > begin)
            rays.push_back({&src.face[size_t(begin)], int(end - begin), Real(col) + Real(0.5), py});
        }
      }
      results.assign(rays.size(), RayResult<Real>());
      if (!rays.empty()) trace_batch(rays.data(), int(rays.size()), results.data());
      size_t next = 0;
      for (int row = region.y0; row < region.y1; ++row) {
        for (int col = region.x0; col < region.x1; ++col) {
          const size_t local =
              size_t(row - src.region.y0) * size_t(sw) + size_t(col - src.region.x0);
          const int64_t begin = src.offset[local], end = src.offset[local + 1];
          RayResult<Real> r;
          if (end > begin) r = results[next++];
          const size_t pix = size_t(row) * size_t(width) + size_t(col);
          float* px = &out.image.rgba[4 * pix];
          px[0] = float(r.r), px[1] = float(r.g), px[2] = float(r.b), px[3] = float(r.a);
          out.steps[pix] = uint32_t(r.steps);
          out.path[pix] = float(r.path);
          out.status[pix] = uint8_t(r.status);
          out.entry[pix] = end > begin ? src.face[size_t(begin)] : -1;
          out.last_entry[pix] = end > begin ? src.face[size_t(begin + r.last_entry)] : -1;
          out.path_before_last[pix] = float(r.path_before_last);
          partial[d].add_status(uint8_t(r.status), uint32_t(r.steps));
          partial[d].cheap_pieces += r.cheap_pieces;
          partial[d].exact_pieces += r.exact_pieces;
          partial[d].error_bound = std::max(partial[d].error_bound, double(r.error_bound));
        }
      }
    };
    const bool slow = fault_injected("slow", int(d), -1);  // test hook, util/fault.h
    // A region whose entries pass the budget is rendered as two halves (the
    // image is the same: a pixel's entry list does not depend on the region).
    std::vector<Tile> regions;
    for (size_t k = 0; k < device_tiles[d].size(); ++k) {
      throw_if_cancelled(ctx.cancel);
      const Tile& tile = tiles[size_t(device_tiles[d][k])];
      if (tile.empty()) continue;
      const auto tile_start = Clock::now();
      ++rep.tiles;
      if (project_all) {
        trace_region(tile, whole);
      } else if (!candidates[k].empty()) {  // else no ray enters: left as cleared
        regions.assign(1, tile);
        while (!regions.empty()) {
          const Tile region = regions.back();
          regions.pop_back();
          const auto p0 = Clock::now();
          try {
            project_faces(mesh, screen, faces, candidates[k].data(), candidates[k].size(), region,
                          height, lists, budget);
          } catch (const EntryBudgetExceeded&) {
            projection_ms += ms_since(p0);
            const auto halves = split_region(region, budget);
            ++partial[d].split_regions;
            regions.push_back(halves[1]);
            regions.push_back(halves[0]);
            continue;
          }
          projection_ms += ms_since(p0);
          partial[d].entries += lists.entries();
          trace_region(region, lists);
        }
      }
      if (slow)
        std::this_thread::sleep_for(
            std::chrono::duration<double, std::milli>(ms_since(tile_start)));
    }
    rep.projection_ms = projection_ms;
    rep.render_ms = ms_since(start);
    rep.steps = partial[d].steps;
  };

  const auto t0 = Clock::now();
  run_on_threads(ndev, work);
  counters.render_ms = ms_since(t0);

  counters.gather(partial, std::move(reports), geometry.projection_ms);
}

// trace(const int32_t* entries, int count, Real px, Real py) -> RayResult<Real>,
// one ray at a time.
template <class Real, class Trace>
void render_tiles_on_threads(const FrameContext& ctx, const std::vector<Tile>& tiles,
                             const std::vector<std::vector<int>>& device_tiles, FrameBuffers& out,
                             FrameCounters& counters, std::vector<Real>& screen, Trace&& trace) {
  render_tile_batches_on_threads<Real>(
      ctx, tiles, device_tiles, out, counters, screen,
      [&](const RayTask<Real>* rays, int n, RayResult<Real>* results) {
        for (int i = 0; i < n; ++i)
          results[i] = trace(rays[i].entries, rays[i].count, rays[i].px, rays[i].py);
      });
}

}  // namespace pray
