// The host backends end to end: watertight traversal at degenerate views,
// golden invariants, cpu against reference, independence of the split.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <type_traits>
#include <vector>

#include "mesh/loaders.h"
#include "mesh/scenes.h"
#include "optics/transfer_function.h"
#include "render/frame_context.h"
#include "render/projection.h"
#include "render/reference/reference_integrator.h"
#include "render/single_frame.h"
#include "test_support.h"
#include "tiling/regular.h"
#include "util/kernel_math.h"
#include "view/camera.h"

namespace pray {
namespace {

FrameResult render(Backend& backend, const TetMesh& mesh, ViewAngles a, int size, double density,
                   const std::string& tf = "rainbow") {
  FrameSpec spec;
  spec.angles = a;
  spec.width = spec.height = size;
  spec.tiles = 4;
  spec.density = density;
  spec.tf = tf;
  return render_frame(backend, mesh, spec);
}

// Watertight traversal: through the convex cube every ray inside the
// footprint travels exactly the cube's thickness along the view (no lost
// rays, no gaps at vertices/edges/faces it runs through).
TEST(Traversal, CubeRaysAtDegenerateViewsAreWatertight) {
  const TetMesh mesh = build_mesh(make_scene("cube:8"));
  auto cpu = make_cpu_backend(2);
  auto ref = make_reference_backend(2);
  struct View {
    ViewAngles a;
    double thickness;  // along the ray for rays through the front face only
  };
  for (const ViewAngles a : {ViewAngles{0, 0, 0}, ViewAngles{0, 90, 0}, ViewAngles{90, 0, 0},
                             ViewAngles{0, 0, 45}, ViewAngles{0, 45, 0}, ViewAngles{45, 0, 0}}) {
    for (Backend* b : {cpu.get(), ref.get()}) {
      SCOPED_TRACE(b->name() + " at " + std::to_string(a.rx) + "," + std::to_string(a.ry) + "," +
                   std::to_string(a.rz));
      const FrameResult r = render(*b, mesh, a, 128, 0.0);
      EXPECT_EQ(r.counters.lost_rays, 0);
      EXPECT_EQ(r.counters.degenerate_rays, 0);
      EXPECT_GT(r.counters.rays, 1000);
      // Views rotated about the view axis only (rz) or by multiples of 90
      // degrees see the cube face-on: every ray crosses a thickness of 2.
      if ((a.rx == 0 && (a.ry == 0 || a.ry == 90)) || a.rx == 90) {
        for (size_t i = 0; i < r.buffers.path.size(); ++i) {
          if (r.buffers.status[i] & PRAY_RAY_ENTERED) {
            ASSERT_NEAR(r.buffers.path[i], 2.0, 1e-5) << i;
          }
        }
      }
    }
  }
}

TEST(Traversal, ShellRaysLeaveAndReenter) {
  const TetMesh mesh = build_mesh(make_scene("shell:16"));
  auto cpu = make_cpu_backend(2);
  // Looking along x (ry = 90): the central ray crosses the shell twice,
  // r from 1 to 0.5 on each side: path ~ 1 (facets make it slightly less).
  const FrameResult r = render(*cpu, mesh, {0, 90, 0}, 65, 0.0);
  EXPECT_EQ(r.counters.lost_rays, 0);
  const size_t centre = 32 * 65 + 32;
  EXPECT_NEAR(r.buffers.path[centre], 1.0, 0.02);
  // Along z (the hole's axis) the central ray misses the mesh entirely.
  const FrameResult down = render(*cpu, mesh, {0, 0, 0}, 65, 0.0);
  EXPECT_EQ(down.buffers.status[centre] & PRAY_RAY_ENTERED, 0u);
  EXPECT_EQ(down.counters.lost_rays, 0);
}

// The plane test (--traversal plane) may take an exit behind the entry; in
// perspective such a step's length, divided by two depths near the
// vanishing point, was huge and negative, and the constant integrator's
// colour became inf and NaN (found by tools/accuracy_study.py).  A step
// back is no step: every pixel finite, opacity within [0, 1].
TEST(Traversal, ThePlaneTestNeverStepsBackInPerspective) {
  const TetMesh mesh = build_mesh(make_scene("cube:32"));
  FrameSettings settings;
  settings.traversal = PRAY_TRAVERSAL_PLANE;
  settings.integrator.kind = PRAY_INTEGRATOR_CONSTANT;
  FrameContext ctx = make_frame_context(mesh, load_transfer_function("rainbow"), settings);
  CameraRequest request;
  request.has_view_angle = true;
  request.values.view_angle = 30;
  const int size = 512;
  ctx.camera = view_camera(resolve_camera(request, mesh, size, size), size, size);
  auto cpu = make_cpu_backend(2);
  FrameBuffers b;
  b.resize(size, size);
  FrameCounters c;
  const std::vector<Tile> tiles = regular_tiles(size, size, 2);
  std::vector<std::vector<int>> devices(2);
  for (size_t t = 0; t < tiles.size(); ++t) devices[t % 2].push_back(int(t));
  cpu->render(ctx, tiles, devices, b, c);
  EXPECT_GT(c.lost_rays, 0);  // the plane test's known failures: lost, not wrong
  for (size_t i = 0; i < b.path.size(); ++i) {
    ASSERT_GE(b.path[i], 0.0f) << i;
    for (int k = 0; k < 4; ++k) ASSERT_TRUE(std::isfinite(b.image.rgba[4 * i + size_t(k)])) << i;
    ASSERT_LE(b.image.rgba[4 * i + 3], 1.0f + 1e-5f) << i;
  }
}

TEST(Golden, ZeroDensityGivesAnEmptyImage) {
  const TetMesh mesh = build_mesh(make_scene("post:6"));
  auto cpu = make_cpu_backend(2);
  const FrameResult r = render(*cpu, mesh, {10, 20, 0}, 64, 0.0);
  for (float v : r.buffers.image.rgba) ASSERT_EQ(v, 0.0f);
  EXPECT_GT(r.counters.rays, 0);
}

TEST(Golden, SymmetricSceneGivesSymmetricImage) {
  // Cube with a radial field, seen face on: mirror-symmetric up to the
  // (small) asymmetry of the Kuhn split's interpolation.
  RawMesh raw = make_scene("cube:16");
  for (size_t i = 0; i < raw.vertex_count(); ++i) {
    const float x = raw.xyz[3 * i], y = raw.xyz[3 * i + 1], z = raw.xyz[3 * i + 2];
    raw.scalar[i] = std::sqrt(x * x + y * y + z * z);
  }
  const TetMesh mesh = build_mesh(raw);
  auto cpu = make_cpu_backend(2);
  const int n = 129;  // odd: the mirror axis is a pixel column
  const FrameResult r = render(*cpu, mesh, {0, 0, 0}, n, 1.0, "grey");
  // Pixel centres exactly on the silhouette belong to one side only (the
  // consistent tie rule of predicates.h): compare where both rays entered.
  auto entered = [&](int x, int y) {
    return (r.buffers.status[size_t(y) * n + size_t(x)] & PRAY_RAY_ENTERED) != 0;
  };
  double sum = 0, max_diff = 0;
  int compared = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      for (int c = 0; c < 4; ++c) {
        if (!entered(x, y) || !entered(n - 1 - x, y)) continue;
        ++compared;
        const double d = r.buffers.image.pixel(x, y)[c] - r.buffers.image.pixel(n - 1 - x, y)[c];
        sum += d * d;
        max_diff = std::max(max_diff, std::fabs(d));
      }
  ASSERT_GT(compared, n * n);
  EXPECT_LT(std::sqrt(sum / compared), 2e-3);
  EXPECT_LT(max_diff, 2e-2);
}

TEST(Backends, CpuMatchesReferenceOnTheAcceptanceScenes) {
  auto cpu = make_cpu_backend(2);
  auto ref = make_reference_backend(2);
  for (const char* scene : {"cube:32", "shell:32", "post:32"}) {
    const TetMesh mesh = build_mesh(make_scene(scene));
    for (const ViewAngles a : {ViewAngles{0, 0, 0}, ViewAngles{0, 30, 0}, ViewAngles{20, 50, 10}}) {
      const FrameResult c = render(*cpu, mesh, a, 128, 1.0);
      const FrameResult r = render(*ref, mesh, a, 128, 1.0);
      double sum = 0;
      for (size_t i = 0; i < c.buffers.image.rgba.size(); ++i) {
        const double d = double(c.buffers.image.rgba[i]) - r.buffers.image.rgba[i];
        sum += d * d;
      }
      const double rmse = std::sqrt(sum / double(c.buffers.image.rgba.size()));
      EXPECT_LT(rmse, 1e-3) << scene;
      EXPECT_EQ(c.counters.lost_rays, 0) << scene;
      EXPECT_EQ(r.counters.lost_rays, 0) << scene;
      // Same traversal in another precision: where a ray runs exactly
      // through vertices the two may walk different (zero-length) tets of
      // the vertex star, but the distance travelled inside is the same.
      for (size_t i = 0; i < c.buffers.path.size(); ++i) {
        if (!(c.buffers.status[i] & PRAY_RAY_TERMINATED)) {
          ASSERT_NEAR(c.buffers.path[i], r.buffers.path[i], 1e-4) << scene << " pixel " << i;
        }
      }
    }
  }
}

TEST(Backends, ImageDoesNotDependOnTilingOrDevices) {
  const TetMesh mesh = build_mesh(make_scene("shell:12"));
  FrameSpec spec;
  spec.angles = {15, 35, 0};
  spec.width = spec.height = 80;
  auto one = make_cpu_backend(1);
  auto three = make_cpu_backend(3);
  spec.tiles = 1;
  const FrameResult a = render_frame(*one, mesh, spec);
  spec.tiles = 7;
  const FrameResult b = render_frame(*three, mesh, spec);
  spec.projection = ProjectionScheme::All;
  const FrameResult c = render_frame(*three, mesh, spec);
  EXPECT_EQ(a.buffers.image.rgba, b.buffers.image.rgba);
  EXPECT_EQ(a.buffers.steps, b.buffers.steps);
  EXPECT_EQ(a.buffers.image.rgba, c.buffers.image.rgba);
}

// Entry lists are budgeted: a tile whose entries pass the budget
// is rendered in parts, and the image is the same.  40 slabs re-enter every
// ray 40 times; PRAY_MEMORY_LIMIT makes the budget (half of it over the
// devices, 32 bytes an entry) smaller than the one tile's 40 per pixel.
TEST(Backends, ATileOverItsEntryBudgetIsSplitAndTheImageIsTheSame) {
  const TetMesh mesh = build_mesh(parse_off("slabs.off", test::slabs_off(40)));
  FrameSpec spec;
  spec.width = spec.height = 128;
  spec.tiles = 1;
  auto cpu = make_cpu_backend(1);
  const FrameResult whole = render_frame(*cpu, mesh, spec);
  EXPECT_EQ(whole.counters.split_regions, 0);
  EXPECT_GT(whole.counters.entries, 40 * 60 * 60);  // the budget's floor is 2^16
  ASSERT_EQ(setenv("PRAY_MEMORY_LIMIT", "4M", 1), 0);
  const FrameResult parts = render_frame(*cpu, mesh, spec);
  unsetenv("PRAY_MEMORY_LIMIT");
  EXPECT_GT(parts.counters.split_regions, 0);
  EXPECT_EQ(parts.counters.entries, whole.counters.entries);
  EXPECT_EQ(parts.counters.lost_rays, 0);
  EXPECT_EQ(whole.buffers.image.rgba, parts.buffers.image.rgba);
  EXPECT_EQ(whole.buffers.steps, parts.buffers.steps);
}

// Entry counts are 64-bit, so that a tile of more than 2^31 entries cannot
// wrap the running total; project_faces refuses a region past its budget.
TEST(Projection, EntryCountsAre64BitAndTheBudgetIsKept) {
  static_assert(std::is_same_v<decltype(EntryLists<float>::offset)::value_type, int64_t>);
  const TetMesh mesh = build_mesh(parse_off("slabs.off", test::slabs_off(8)));
  FrameContext ctx;
  ctx.mesh = &mesh;
  ctx.camera = fit_camera(mesh, {0, 0, 0}, 32, 32);
  std::vector<float> screen;
  screen_vertices(mesh, ctx.camera, screen);
  const VisibleFaces faces = find_visible_faces(mesh, screen, 32, 32);
  std::vector<int32_t> every(faces.size());
  for (size_t i = 0; i < every.size(); ++i) every[i] = int32_t(i);
  EntryLists<float> lists;
  project_faces(mesh, screen, faces, every.data(), every.size(), Tile{0, 0, 32, 32}, 32, lists);
  const int64_t all = lists.entries();
  EXPECT_GT(all, 8 * 15 * 15);
  EXPECT_NO_THROW(project_faces(mesh, screen, faces, every.data(), every.size(), Tile{0, 0, 32, 32},
                                32, lists, all));
  EXPECT_THROW(project_faces(mesh, screen, faces, every.data(), every.size(), Tile{0, 0, 32, 32},
                             32, lists, all - 1),
               EntryBudgetExceeded);
}

// A crack (coincident faces under different vertex ids) renders as the mesh
// without it: a ray leaves the first cube there and enters the second at
// once, no ray lost, the colour within rounding.  Seen along the stack and
// at an angle.
TEST(Backends, ACrackOfCoincidentFacesRendersLikeTheJoinedMesh) {
  const TetMesh crack = build_mesh(test::cracked_cubes(true));
  const TetMesh joined = build_mesh(test::cracked_cubes(false));
  ASSERT_EQ(crack.report.coincident_faces, 4);
  auto cpu = make_cpu_backend(2);
  for (const ViewAngles a : {ViewAngles{0, 0, 0}, ViewAngles{30, 20, 10}, ViewAngles{90, 0, 0}}) {
    const FrameResult c = render(*cpu, crack, a, 48, 2.0);
    const FrameResult j = render(*cpu, joined, a, 48, 2.0);
    EXPECT_EQ(c.counters.lost_rays, 0);
    EXPECT_EQ(c.counters.rays, j.counters.rays);
    ASSERT_EQ(c.buffers.image.rgba.size(), j.buffers.image.rgba.size());
    float worst = 0;
    for (size_t i = 0; i < c.buffers.image.rgba.size(); ++i)
      worst = std::max(worst, std::fabs(c.buffers.image.rgba[i] - j.buffers.image.rgba[i]));
    EXPECT_LT(worst, 1e-5f) << a.rx << "," << a.ry << "," << a.rz;
  }
}

}  // namespace
}  // namespace pray
