// The frame planner (host/plan): planned frames, adapted from the last one,
// give the same entry buffers under every projection scheme (section 4.2).
#include <gtest/gtest.h>

#include "mesh/scenes.h"
#include "optics/transfer_function.h"
#include "plan/estimate_warp.h"
#include "plan/frame_planner.h"
#include "render/projection.h"
#include "render/single_frame.h"
#include "view/camera.h"

namespace pray {
namespace {

TEST(Planner, ProjectionSchemesGiveIdenticalEntryBuffers) {
  const TetMesh mesh = build_mesh(make_scene("shell:16"));
  auto cpu = make_cpu_backend(3);
  PlannerOptions po;
  FramePlanner planner(po);
  FrameResult results[3];
  const ProjectionScheme schemes[3] = {ProjectionScheme::All, ProjectionScheme::Tiles,
                                       ProjectionScheme::Quadtree};
  const TransferFunction tf = load_transfer_function("rainbow");
  FrameContext ctx;
  ctx.mesh = &mesh;
  ctx.camera = fit_camera(mesh, {20, 40, 0}, 120, 100);
  ctx.tf = tf.packed(1.0);
  ctx.tf_points = tf.size();
  // Two frames so that the second one uses an adapted (irregular) quadtree.
  FrameBuffers warm;
  warm.resize(120, 100);
  FrameCounters wc;
  const FramePlan& p0 = planner.plan(120, 100, 3, {});
  ctx.quadtree = &p0.quadtree;
  cpu->render(ctx, p0.tiles, p0.assignment, warm, wc);
  planner.observe({120, 100, warm.steps.data(), warm.path.data(), warm.status.data()},
                  ctx.camera.scale);
  const FramePlan& plan = planner.plan(120, 100, 3, {});
  ASSERT_TRUE(plan.critical_w.has_value());
  ctx.quadtree = &plan.quadtree;
  for (int s = 0; s < 3; ++s) {
    ctx.projection = schemes[s];
    results[s].buffers.resize(120, 100);
    cpu->render(ctx, plan.tiles, plan.assignment, results[s].buffers, results[s].counters);
  }
  EXPECT_EQ(results[0].buffers.entry, results[1].buffers.entry);
  EXPECT_EQ(results[0].buffers.entry, results[2].buffers.entry);
  EXPECT_EQ(results[0].buffers.image.rgba, results[2].buffers.image.rgba);
  EXPECT_EQ(results[1].buffers.steps, results[2].buffers.steps);
}

}  // namespace
}  // namespace pray

namespace pray {
namespace {

struct PlannedFrame {
  size_t tiles = 0;
  double estimate_error = -1, virtual_imbalance = -1;
};

// `frames` frames of an orbit of `stride` degrees, planned for `devices`
// devices (and `virtual_devices`), rendered by the cpu backend, observed.
// The fitted parallel view, or a perspective vtkCamera as ParaView resets
// it (view angle 30) orbiting its focal point.
std::vector<PlannedFrame> orbit(const std::string& scene, int size, double stride, int frames,
                                int devices, int virtual_devices, int warp_points,
                                bool perspective = false) {
  const TetMesh mesh = build_mesh(make_scene(scene));
  auto cpu = make_cpu_backend(devices);
  PlannerOptions po;
  po.virtual_devices = virtual_devices;
  po.warp_points = warp_points;
  FramePlanner planner(po);
  FrameContext ctx = make_frame_context(mesh, load_transfer_function("rainbow"), FrameSettings{});
  ctx.projection = ProjectionScheme::Quadtree;
  std::vector<PlannedFrame> out;
  std::vector<float> depth;
  for (int f = 0; f < frames; ++f) {
    if (perspective) {
      ctx.camera = view_camera(
          pray::orbit(resolve_camera(CameraRequest{}, mesh, size, size), 30 + f * stride), size,
          size);
    } else {
      ctx.camera = fit_camera(mesh, {20, 30 + f * stride, 0}, size, size);
    }
    const FramePlan& plan = planner.plan(size, size, devices, {}, &ctx.camera);
    ctx.quadtree = &plan.quadtree;
    FrameResult r;
    r.buffers.resize(size, size);
    cpu->render(ctx, plan.tiles, plan.assignment, r.buffers, r.counters);
    entry_depths(mesh, ctx.camera, r.buffers.entry, depth);
    const FrameObservation seen =
        planner.observe({size, size, r.buffers.steps.data(), r.buffers.path.data(),
                         r.buffers.status.data(), &ctx.camera, depth.data()},
                        ctx.camera.scale);
    out.push_back({plan.tiles.size(), seen.estimate_error.value_or(-1),
                   seen.virtual_load_imbalance.value_or(-1)});
  }
  return out;
}

// Section 4.1.1's "as few areas as possible": the adjustment stops at the
// first tree whose tiles Makespan balances (PlannerOptions::balance_target).
TEST(Planner, AsFewTilesAsBalanceNeeds) {
  for (const char* scene : {"cube:32", "post:32", "shell:32"}) {
    SCOPED_TRACE(scene);
    for (const auto& f : orbit(scene, 256, 2, 4, 1, 0, 4)) EXPECT_LE(f.tiles, 16u);
    const auto many = orbit(scene, 256, 2, 4, 1, 64, 4);
    for (size_t k = 1; k < many.size(); ++k) {
      EXPECT_LE(many[k].tiles, 16u * 64u);
      EXPECT_GE(many[k].tiles, 14u * 64u);
      // measured costs (steps: deterministic); the shell's hole is what the
      // warp's one span a ray models least well (docs/algorithms.md)
      EXPECT_LE(many[k].virtual_imbalance, std::string(scene) == "shell:32" ? 0.04 : 0.03);
    }
  }
}

// A ray the opacity cut-off stopped costs what reaching the cut-off costs:
// zoomed in 3x (each old pixel's ray now stands for 9 pixels, 3 apart
// along rows and columns), stopped rays keep their cost per pixel, the gaps
// between them bridged, while rays that ran to their end spread their cost
// as mass (the total kept).
TEST(Planner, StoppedRaysMoveAsValuesAndTheOthersAsMass) {
  const int n = 60;
  Camera from;
  from.width = from.height = n;
  from.origin_x = from.origin_y = n / 2.0;
  Camera to = from;
  to.scale = 3;
  std::vector<double> cost(size_t(n) * n, 0.0);
  std::vector<float> depth(cost.size(), 0.0f), path(cost.size(), 0.0f);
  std::vector<uint8_t> stopped(cost.size(), 0), ran(cost.size(), PRAY_RAY_ENTERED);
  for (int r = 20; r < 40; ++r)  // the centre third, which fills the zoomed view
    for (int c = 20; c < 40; ++c) {
      const size_t i = size_t(r) * n + size_t(c);
      cost[i] = 10;
      stopped[i] = PRAY_RAY_ENTERED | PRAY_RAY_TERMINATED;
    }
  std::vector<double> as_value, as_mass;
  warp_costs(cost, depth.data(), path.data(), stopped.data(), from, to, 4, as_value);
  warp_costs(cost, depth.data(), path.data(), ran.data(), from, to, 4, as_mass);
  double mass = 0;
  for (int r = 3; r < n - 3; ++r)  // away from the view's edge
    for (int c = 3; c < n - 3; ++c) {
      const size_t i = size_t(r) * n + size_t(c);
      EXPECT_NEAR(as_value[i], 10.0, 1e-4) << r << " " << c;
      mass += as_mass[i];
    }
  double total = 0;
  for (const double v : as_mass) total += v;
  EXPECT_NEAR(total, 400 * 10.0, 1e-2);  // mass kept: 20 x 20 rays of 10
  EXPECT_NEAR(mass / double((n - 6) * (n - 6)), 10.0 / 9, 0.05);
}

// The estimate follows the camera: the last frame's costs warped to the new
// view (plan/estimate_warp.h) predict the next frame's per-pixel costs
// better than the costs where they were, in parallel and perspective views.
TEST(Planner, TheWarpedEstimateFollowsTheMotion) {
  for (const bool perspective : {false, true})
    for (const char* scene : {"cube:32", "post:32"}) {
      SCOPED_TRACE(std::string(scene) + (perspective ? " perspective" : " parallel"));
      for (const double stride : {2.0, 6.0}) {
        const auto warped = orbit(scene, 192, stride, 2, 4, 0, 4, perspective);
        const auto kept = orbit(scene, 192, stride, 2, 4, 0, 0, perspective);
        EXPECT_LT(warped[1].estimate_error, 0.9 * kept[1].estimate_error) << stride;
        EXPECT_LT(warped[1].estimate_error, stride < 3 ? 0.05 : 0.10) << stride;
      }
    }
}

}  // namespace
}  // namespace pray
