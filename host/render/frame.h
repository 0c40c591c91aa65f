// host/render/frame.h — what every backend receives and returns for a frame.
// Owns: tiles, the per-frame context (camera, transfer function, integrator,
// precision, limits), the frame buffers (image, per-pixel cost and status) and
// the counters of a frame.  Must not know how tiles were chosen or assigned.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/image.h"
#include "mesh/mesh.h"
#include "tiling/quadtree.h"
#include "tiling/tile.h"
#include "util/cancel.h"
#include "view/camera.h"

namespace pray {

enum class Precision { Float, Double };
enum class ProjectionScheme { All, Tiles, Quadtree };

struct IntegratorConfig {
  int kind = PRAY_INTEGRATOR_AUTO;  // PRAY_INTEGRATOR_* (types.h); docs/accuracy.md
  int substeps = 4;                 // linear: sub-steps per segment
  double tolerance = 1e-3;          // auto: bound on every pixel's RGBA error (docs/accuracy.md)
  int table_size = 256;             // preintegrated: n x n table
};

struct FrameContext {
  const TetMesh* mesh = nullptr;
  Camera camera;
  std::vector<float> tf;  // packed transfer function, density applied (tf.h)
  int tf_points = 0;
  IntegratorConfig integrator;
  std::vector<float> preintegration;  // n x n x 4 table (preintegrated only)
  int traversal = PRAY_TRAVERSAL_WATERTIGHT;
  Precision precision = Precision::Float;
  ProjectionScheme projection = ProjectionScheme::Tiles;
  // The (sub-)quadtree whose leaves are the tiles, leaf tile = index into the
  // tiles given to render() (faces-per-quadtree); null for regular tiles,
  // which then project faces-per-tile.
  const SubQuadtree* quadtree = nullptr;
  double cutoff = 1e-4;  // early ray termination: stop when transmittance <= cutoff
  int64_t step_cap = 0;  // steps per ray before it counts as lost (0: number of tets + 16)
  // Raised from another thread: the backends stop between tiles (util/cancel.h).
  const CancelFlag* cancel = nullptr;

  // auto: the integration's share of the pixel's error budget, the tolerance
  // less what the opacity cut-off may leave behind (at most the cut-off's
  // transmittance in each channel): docs/accuracy.md, "The per-pixel tolerance".
  double integration_budget() const {
    return integrator.tolerance > cutoff ? integrator.tolerance - cutoff : 0.0;
  }

  int64_t effective_step_cap() const {
    const int64_t tets = mesh ? int64_t(mesh->tets.size()) : 0;
    const int64_t cap = step_cap > 0 ? step_cap : tets + 16;
    return cap > INT32_MAX ? INT32_MAX : cap;
  }
};

// Full-image outputs.  Only pixels of rendered tiles are written, and of
// those only where a ray could enter the mesh: a tile that no visible
// boundary face overlaps keeps what resize() set, which is what a ray that
// missed the mesh leaves (so resize() before every frame).
struct FrameBuffers {
  Image image;                  // premultiplied RGBA
  std::vector<uint32_t> steps;  // per-pixel cost: tetrahedron steps of its ray
  std::vector<float> path;      // per-pixel cost: world length of the ray inside the mesh
  std::vector<uint8_t> status;  // PRAY_RAY_* bits
  std::vector<int32_t> entry;   // first entry face of the ray (face code), -1 if none
  // The ray's last entry (its last span, when it left the mesh and came back:
  // rays through holes): its face code (-1 if none) and the world length
  // walked before it (0 for a ray of one span).  The warped estimate places
  // a ray's cost along its spans (plan/estimate_warp.h).
  std::vector<int32_t> last_entry;
  std::vector<float> path_before_last;

  // Sized for width x height with what a frame's renders write and read
  // cleared: the pixels of `tiles` in every buffer, and the whole image when
  // `whole_image` (the master's: the other ranks send only their busy
  // pixels).  Storage reused; a new size clears everything.  The clearing
  // spread over `threads` (disjoint tiles, bands of the image).
  void reset(int width, int height, const std::vector<Tile>& tiles, bool whole_image,
             int threads = 1);
  // The image's pixels of `tiles` cleared, nothing else (its size unchanged).
  void clear_image(const std::vector<Tile>& tiles);

  void resize(int width, int height) {  // every pixel cleared, storage reused
    image.width = width;
    image.height = height;
    image.rgba.assign(size_t(width) * size_t(height) * 4, 0.0f);
    steps.assign(size_t(width) * size_t(height), 0);
    path.assign(size_t(width) * size_t(height), 0.0f);
    status.assign(size_t(width) * size_t(height), 0);
    entry.assign(size_t(width) * size_t(height), -1);
    last_entry.assign(size_t(width) * size_t(height), -1);
    path_before_last.assign(size_t(width) * size_t(height), 0.0f);
  }
};

struct DeviceReport {
  int rank = 0;
  int device = 0;
  int tiles = 0;
  double estimated_cost = 0;
  double projection_ms = 0;
  double render_ms = 0;  // projection + traversal of its tiles
  int64_t steps = 0;
};

struct FrameCounters {
  int64_t rays = 0;   // rays that entered the mesh
  int64_t steps = 0;  // ray-tetrahedron steps
  int64_t lost_rays = 0;
  int64_t degenerate_rays = 0;                 // rays that needed the fallback exit at least once
  int64_t terminated_rays = 0;                 // stopped by the opacity cut-off
  int64_t cheap_pieces = 0, exact_pieces = 0;  // --integrator auto: the mix
  double error_bound = 0;     // auto, exact: the largest pixel error bound (max, not a sum)
  int64_t entries = 0;        // entry-list entries projected on the host
  int64_t split_regions = 0;  // regions split in two to keep their entries in budget
  double rotation_ms = 0;
  double projection_ms = 0;  // mean over devices
  double render_ms = 0;      // wall time of the parallel tile work
  std::vector<DeviceReport> devices;

  // Adds another partial count (a device's or a rank's) to this one: every
  // count of the struct, so that no caller sums them field by field.
  void add(const FrameCounters& o) {
    rays += o.rays;
    steps += o.steps;
    lost_rays += o.lost_rays;
    degenerate_rays += o.degenerate_rays;
    terminated_rays += o.terminated_rays;
    cheap_pieces += o.cheap_pieces;
    exact_pieces += o.exact_pieces;
    error_bound = error_bound > o.error_bound ? error_bound : o.error_bound;
    entries += o.entries;
    split_regions += o.split_regions;
  }
  // Per-device partial counts and reports into the frame's: sums, mean
  // projection time over devices on top of the shared part, the reports.
  void gather(const std::vector<FrameCounters>& partial, std::vector<DeviceReport> reports,
              double shared_projection_ms) {
    double projection_sum = 0;
    for (size_t d = 0; d < partial.size(); ++d) {
      add(partial[d]);
      projection_sum += reports[d].projection_ms;
    }
    projection_ms =
        shared_projection_ms + (partial.empty() ? 0.0 : projection_sum / double(partial.size()));
    devices = std::move(reports);
  }

  // Adds per-pixel status/steps of a finished region.
  void add_status(uint8_t status, uint32_t steps_of_ray) {
    if (status & PRAY_RAY_ENTERED) ++rays;
    if (status & PRAY_RAY_LOST) ++lost_rays;
    if (status & PRAY_RAY_DEGENERATE) ++degenerate_rays;
    if (status & PRAY_RAY_TERMINATED) ++terminated_rays;
    steps += steps_of_ray;
  }
};

}  // namespace pray
