// The frame planner (host/plan): planned frames, adapted from the last one,
// give the same entry buffers under every projection scheme (section 4.2).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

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

// A parallel n x n screen centred on the origin at one pixel a unit.
Camera centred_screen(int n) {
  Camera c;
  c.width = c.height = n;
  c.origin_x = c.origin_y = n / 2.0;
  return c;
}

struct PlannedFrame {
  size_t tiles = 0;
  double estimate_error = -1, virtual_imbalance = -1;
};

// `frames` frames of an orbit of `stride` degrees, planned for `devices`
// devices (and `virtual_devices`), rendered by the cpu backend, observed.
// The fitted parallel view, or a perspective vtkCamera as ParaView resets
// it (view angle 30) orbiting its focal point.
// With `lag` 2 (--pipeline) frame f+1 is planned before frame f is
// observed, from frame f-1's costs, from frame 1 on (as render_command.cpp).
std::vector<PlannedFrame> orbit(const std::string& scene, int size, double stride, int frames,
                                int devices, int virtual_devices, int warp_points,
                                bool perspective = false, bool spans = true, int lag = 1) {
  const TetMesh mesh = build_mesh(make_scene(scene));
  auto cpu = make_cpu_backend(devices);
  PlannerOptions po;
  po.virtual_devices = virtual_devices;
  po.warp_points = warp_points;
  po.lag = lag;
  FramePlanner planner(po);
  FrameContext ctx = make_frame_context(mesh, load_transfer_function("rainbow"), FrameSettings{});
  ctx.projection = ProjectionScheme::Quadtree;
  std::vector<PlannedFrame> out;
  std::vector<float> depth, last_depth;
  const auto camera = [&](int f) {
    return perspective ? view_camera(pray::orbit(resolve_camera(CameraRequest{}, mesh, size, size),
                                                 30 + f * stride),
                                     size, size)
                       : fit_camera(mesh, {20, 30 + f * stride, 0}, size, size);
  };
  std::vector<Camera> cameras;
  std::vector<const FramePlan*> plans;
  const auto plan_frame = [&](int f) {
    cameras.push_back(camera(f));
    plans.push_back(&planner.plan(size, size, devices, {}, &cameras.back()));
  };
  cameras.reserve(size_t(frames) + 1);
  for (int f = 0; f < frames; ++f) {
    if (lag < 2 || f <= 1) plan_frame(f);
    if (lag >= 2 && f >= 1 && f + 1 < frames) plan_frame(f + 1);  // while frame f renders
    ctx.camera = cameras[size_t(f)];
    const FramePlan& plan = *plans[size_t(f)];
    ctx.quadtree = &plan.quadtree;
    FrameResult r;
    r.buffers.resize(size, size);
    cpu->render(ctx, plan.tiles, plan.assignment, r.buffers, r.counters);
    entry_depths(mesh, ctx.camera, r.buffers.entry, depth, &r.buffers.last_entry, &last_depth);
    const FrameObservation seen = planner.observe(
        {size, size, r.buffers.steps.data(), r.buffers.path.data(), r.buffers.status.data(),
         &ctx.camera, depth.data(), spans ? last_depth.data() : nullptr,
         spans ? r.buffers.path_before_last.data() : nullptr},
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
    // a few devices: the last tree's nodes that Rule 1 keeps are joined back
    // to the cap (Quadtree::join_cheapest)
    for (const size_t p : {2u})
      for (const auto& f : orbit(scene, 256, 2, 4, 1, int(p), 4)) EXPECT_LE(f.tiles, 16u * p) << p;
    const auto many = orbit(scene, 256, 2, 4, 1, 64, 4);
    for (size_t k = 1; k < many.size(); ++k) {
      EXPECT_LE(many[k].tiles, 16u * 64u);
      EXPECT_GE(many[k].tiles, 14u * 64u);
      // measured costs (steps: deterministic); the shell's rays through its
      // hole warped with both spans (RayPaths)
      EXPECT_LE(many[k].virtual_imbalance, 0.03);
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
  const Camera from = centred_screen(n);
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
  warp_costs(cost, {depth.data(), path.data(), nullptr, nullptr, stopped.data()}, from, to, 4,
             as_value);
  warp_costs(cost, {depth.data(), path.data(), nullptr, nullptr, ran.data()}, from, to, 4, as_mass);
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

// --pipeline's estimate (PlannerOptions::lag 2): frame f+1 planned before
// frame f is observed, from frame f-1's costs warped two frames (frame 1
// from frame 0's, as without it).  It follows
// the motion too: better than those costs where they were, and within the
// one-frame warp's bound for the motion of two frames (2 x 2 degrees:
// 10%, the 6-degree target); at most two frames in flight.
TEST(Planner, APipelinedEstimateIsWarpedTwoFrames) {
  for (const bool perspective : {false, true})
    for (const char* scene : {"cube:32", "post:32"}) {
      SCOPED_TRACE(std::string(scene) + (perspective ? " perspective" : " parallel"));
      const auto warped = orbit(scene, 192, 2, 4, 4, 0, 4, perspective, true, 2);
      const auto kept = orbit(scene, 192, 2, 4, 4, 0, 0, perspective, true, 2);
      const auto serial = orbit(scene, 192, 2, 2, 4, 0, 4, perspective);
      EXPECT_EQ(warped[1].estimate_error, serial[1].estimate_error);  // from frame 0, as serial
      for (size_t f = 2; f < warped.size(); ++f) {
        EXPECT_LT(warped[f].estimate_error, 0.9 * kept[f].estimate_error) << f;
        EXPECT_LT(warped[f].estimate_error, 0.10) << f;
      }
    }
  PlannerOptions po;
  FramePlanner one_ahead(po);  // lag 1: a frame is observed before the next is planned
  one_ahead.plan(64, 64, 2, {});
  EXPECT_THROW(one_ahead.plan(64, 64, 2, {}), std::logic_error);
  po.lag = 2;
  FramePlanner two_ahead(po);
  two_ahead.plan(64, 64, 2, {});
  two_ahead.plan(64, 64, 2, {});
  EXPECT_THROW(two_ahead.plan(64, 64, 2, {}), std::logic_error);
  std::vector<uint32_t> steps(64 * 64, 1);
  std::vector<float> path(64 * 64, 1.0f);
  std::vector<uint8_t> status(64 * 64, 0);
  const MeasuredFrame seen{64, 64, steps.data(), path.data(), status.data()};
  two_ahead.observe(seen, 1);
  two_ahead.observe(seen, 1);
  EXPECT_THROW(two_ahead.observe(seen, 1), std::logic_error);  // a frame never planned
}

// The shell's rays through its hole are two spans: warped with both, its
// estimate errs less than warped as one span from the entry, and 64 devices
// balance within 3% (one span: up to 3.4% on this orbit).
TEST(Planner, RaysThroughAHoleAreWarpedWithBothSpans) {
  const auto both = orbit("shell:32", 256, 2, 5, 1, 64, 4);
  const auto one = orbit("shell:32", 256, 2, 5, 1, 64, 4, false, false);
  for (size_t k = 1; k < both.size(); ++k) {
    EXPECT_LT(both[k].estimate_error, 0.85 * one[k].estimate_error) << k;
    EXPECT_LE(both[k].virtual_imbalance, 0.03) << k;
  }
}

// A ray that leaves the mesh and comes back (RayPaths): its cost moves with
// both spans.  One ray through cube:4 (2 units wide), 0.3 units of path in
// two spans a unit apart, turned 12 degrees: the warped mass's centre is the spans' centres carried
// to the new view, weighted by their lengths (the warp's map is affine, its points even along each
// span, the bilinear splat keeps a centre), in parallel and perspective; without the spans it lands
// where one span from the entry would, pixels off.
TEST(Planner, TwoSpanRaysMoveWithBothSpans) {
  const TetMesh mesh = build_mesh(make_scene("cube:4"));
  const int n = 96;
  for (const bool perspective : {false, true}) {
    SCOPED_TRACE(perspective ? "perspective" : "parallel");
    Camera from, to;
    if (perspective) {
      const ViewCamera start = resolve_camera(CameraRequest{}, mesh, n, n);
      from = view_camera(start, n, n);
      to = view_camera(pray::orbit(start, 12), n, n);
    } else {
      from = fit_camera(mesh, {0, 0, 0}, n, n);
      to = fit_camera(mesh, {0, 12, 0}, n, n);
    }
    const int col = 40, row = 50;
    const size_t i = size_t(row) * n + col;
    const double x = from.pixel_x(col), y = from.pixel_y(row);
    // the ray's points: the entry a unit in front of the centre, spans of
    // 0.1 and 0.2 units, the last entry 1.1 units further on
    const glm::dvec3 ahead = perspective
                                 ? glm::normalize(from.from_screen(x, y, 1.0) - from.center)
                                 : from.from_screen(x, y, -1.0) - from.from_screen(x, y, 0.0);
    const glm::dvec3 centre = from.from_screen(x, y, perspective ? 1.0 : 0.0);
    const glm::dvec3 entry = centre - 1.0 * ahead, last = entry + 1.1 * ahead;
    std::vector<double> cost(size_t(n) * n, 0.0);
    cost[i] = 300;
    std::vector<float> depth(cost.size(), NAN), path(cost.size(), 0.0f),
        last_depth(cost.size(), NAN), before(cost.size(), 0.0f);
    std::vector<uint8_t> status(cost.size(), 0);
    depth[i] = float(from.to_screen(entry).z);
    last_depth[i] = float(from.to_screen(last).z);
    path[i] = 0.3f;
    before[i] = 0.1f;
    status[i] = PRAY_RAY_ENTERED;
    const auto centroid = [&](const std::vector<double>& m) {
      double sx = 0, sy = 0, sm = 0;
      for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c) {
          const double v = m[size_t(r) * n + c];
          sx += v * to.pixel_x(c), sy += v * to.pixel_y(r), sm += v;
        }
      return glm::dvec3(sx / sm, sy / sm, sm);
    };
    std::vector<double> spans, one_span;
    warp_costs(cost, {depth.data(), path.data(), last_depth.data(), before.data(), status.data()},
               from, to, 12, spans);
    warp_costs(cost, {depth.data(), path.data(), nullptr, nullptr, status.data()}, from, to, 12,
               one_span);
    // Parallel: the centre of each span carried, weighted 1 : 2.  In
    // perspective the carried points are no longer even on the new screen:
    // the exact centre is their mean, each point carried.
    glm::dvec3 expected(0.0);
    const auto add_span = [&](const glm::dvec3& start, double length, int k, double weight) {
      for (int j = 0; j < k; ++j)
        expected += weight / k * to.to_screen(start + (j + 0.5) * length / k * ahead);
    };
    add_span(entry, 0.1, 4, 1.0 / 3.0);  // 12 points shared 1 : 2 by length
    add_span(last, 0.2, 8, 2.0 / 3.0);
    const glm::dvec3 got = centroid(spans), without = centroid(one_span);
    EXPECT_NEAR(got.z, 300.0, 1e-3);  // nothing left the screen
    EXPECT_NEAR(got.x, expected.x, 0.02);
    EXPECT_NEAR(got.y, expected.y, 0.02);
    EXPECT_GT(std::fabs(without.x - expected.x), 1.0);
  }
}

// A face edge-on or turned away in the last frame and seen now: its pixels
// are exactly the strip the turn brings into view, and none while the same
// faces stay in view.
TEST(Planner, NewlySeenPixelsAreThoseOfFacesTheLastViewDidNotSee) {
  const TetMesh mesh = build_mesh(make_scene("cube:4"));
  const int n = 96;
  const Camera front = fit_camera(mesh, {0, 0, 0}, n, n);
  const Camera turned = fit_camera(mesh, {0, 10, 0}, n, n);
  const Camera more = fit_camera(mesh, {0, 12, 0}, n, n);
  std::vector<uint8_t> seen, covered, none;
  std::vector<float> fresh_path;
  visible_pixels(mesh, front, turned, seen, &fresh_path);
  // the turned view's footprint: the pixels its rays enter
  FrameContext ctx = make_frame_context(mesh, load_transfer_function("rainbow"), FrameSettings{});
  ctx.camera = turned;
  auto cpu = make_cpu_backend(1);
  FrameResult r;
  r.buffers.resize(n, n);
  cpu->render(ctx, {Tile{0, 0, n, n}}, {{0}}, r.buffers, r.counters);
  int strip = 0, outside = 0, footprint = 0, covered_wrong = 0;
  for (size_t i = 0; i < seen.size(); ++i) {
    const bool fresh = seen[i] & kPixelNewlySeen, entered = r.buffers.status[i] & PRAY_RAY_ENTERED;
    strip += fresh;
    outside += fresh && !entered;
    footprint += entered;
    // covered: exactly the pixels whose rays enter the mesh
    covered_wrong += bool(seen[i] & kPixelCovered) != entered;
  }
  EXPECT_GT(footprint, 0);
  EXPECT_EQ(covered_wrong, 0) << "of " << footprint;
  // a newly seen ray's path to where it first leaves the mesh, and a rim
  // ray's to where it last does: the convex cube's whole chord, which the
  // render measured
  int paths = 0, rim = 0;
  for (size_t i = 0; i < seen.size(); ++i)
    if ((seen[i] & (kPixelNewlySeen | kPixelEdge)) && (r.buffers.status[i] & PRAY_RAY_ENTERED)) {
      ASSERT_FALSE(std::isnan(fresh_path[i])) << i;
      EXPECT_NEAR(fresh_path[i], r.buffers.path[i], 1e-3) << i;
      ++paths;
      rim += (seen[i] & kPixelEdge) != 0;
    } else {
      EXPECT_TRUE(std::isnan(fresh_path[i])) << i;
    }
  EXPECT_GT(paths, rim);
  EXPECT_GT(rim, 0);
  // the side face: the cube's depth (a fit's 2 units) times sin 10 deg, in
  // pixels, along its height
  const double width = 2 * turned.scale * std::sin(10 * M_PI / 180);
  EXPECT_GT(strip, 0.7 * width * 2 * turned.scale);
  EXPECT_LT(strip, 1.3 * width * 2 * turned.scale);
  EXPECT_EQ(outside, 0);
  visible_pixels(mesh, turned, more, none);
  EXPECT_EQ(std::count_if(none.begin(), none.end(), [](uint8_t s) { return s & kPixelNewlySeen; }),
            0);
}

// The bilinear splat spreads a silhouette's rays half a pixel past it; the
// new camera's coverage (visible_pixels' kPixelCovered) says which
// pixels' rays will miss the mesh, and those cost nothing (the estimate
// error counts each such pixel as a whole miss).  A 20 x 20 block of rays
// moved a third of a pixel right: the column past its new right edge gets
// a third of each ray's mass without the coverage, nothing with it, and
// the block itself is unchanged.  A grazing ray on the rim costs its
// share of path: the splat's cost per unit of path times its own path.
TEST(Planner, PixelsThatWillMissTheMeshCostNothing) {
  const int n = 40;
  const Camera from = centred_screen(n);
  Camera to = from;
  to.origin_x += 1.0 / 3;
  std::vector<double> cost(size_t(n) * n, 0.0);
  std::vector<float> depth(cost.size(), 0.0f), path(cost.size(), 1.0f);
  std::vector<uint8_t> status(cost.size(), 0), coverage(cost.size(), 0);
  for (int r = 10; r < 30; ++r)
    for (int c = 10; c < 30; ++c) {
      cost[size_t(r) * n + size_t(c)] = 9;
      status[size_t(r) * n + size_t(c)] = PRAY_RAY_ENTERED;
      coverage[size_t(r) * n + size_t(c)] = kPixelCovered;  // the block's centres stay inside
    }
  std::vector<double> with, without;
  const RayPaths rays{depth.data(), path.data(), nullptr, nullptr, status.data()};
  warp_costs(cost, rays, from, to, 1, with, coverage.data());
  warp_costs(cost, rays, from, to, 1, without);
  for (int r = 11; r < 29; ++r) {
    EXPECT_NEAR(without[size_t(r) * n + 30], 3.0, 1e-4) << r;  // a third of a ray's mass
    EXPECT_EQ(with[size_t(r) * n + 30], 0.0) << r;
    for (int c = 10; c < 30; ++c)
      EXPECT_EQ(with[size_t(r) * n + size_t(c)], without[size_t(r) * n + size_t(c)]) << r << c;
  }
  // The block's right column as a silhouette's rim (kPixelEdge) whose rays
  // will walk 0.3 of the 1 the block's rays walked: the mass's cost per
  // unit of path (9) times 0.3; elsewhere nothing changes.
  std::vector<float> fresh(cost.size(), std::numeric_limits<float>::quiet_NaN());
  for (int r = 10; r < 30; ++r) {
    coverage[size_t(r) * n + 29] |= kPixelEdge;
    fresh[size_t(r) * n + 29] = 0.3f;
  }
  std::vector<double> rim;
  warp_costs(cost, rays, from, to, 1, rim, coverage.data(), fresh.data());
  for (int r = 11; r < 29; ++r) {
    EXPECT_NEAR(rim[size_t(r) * n + 29], 9 * 0.3, 1e-4) << r;
    EXPECT_EQ(rim[size_t(r) * n + 28], with[size_t(r) * n + 28]) << r;
  }
}

// A ray the cut-off will stop, entering by a face the last frame did not
// see, costs what its neighbours' stopped rays cost: the newly seen
// columns take the nearest stopped rays' value; rays that ran to their end
// are left to the mass (the matter behind a new face was crossed by others).
// A new ray with less to walk than the neighbours walked before they
// stopped (visible_pixels' fresh path: near a new face's far edge) costs
// that share of their value.
TEST(Planner, NewlySeenPixelsTakeTheirNeighboursStoppedCost) {
  const int n = 60;
  const Camera cam = centred_screen(n);
  std::vector<double> cost(size_t(n) * n, 0.0);
  std::vector<float> depth(cost.size(), 0.0f), path(cost.size(), 0.0f);
  std::vector<float> fresh(cost.size(), std::numeric_limits<float>::quiet_NaN());
  std::vector<uint8_t> stopped(cost.size(), 0), ran(cost.size(), 0), seen(cost.size(), 0);
  for (int r = 10; r < 50; ++r)
    for (int c = 10; c < 50; ++c) {
      const size_t i = size_t(r) * n + size_t(c);
      cost[i] = c < 30 ? 6 : 10;  // the nearest stopped ray decides
      path[i] = 2.0f;             // walked before the cut-off
      stopped[i] = PRAY_RAY_ENTERED | PRAY_RAY_TERMINATED;
      ran[i] = PRAY_RAY_ENTERED;
    }
  for (int r = 10; r < 50; ++r)
    for (int c = 10; c < 58; ++c)  // the rays' footprint, and the new face beside it
      seen[size_t(r) * n + size_t(c)] = c < 50 ? kPixelCovered : kPixelCovered | kPixelNewlySeen;
  std::vector<double> filled, plain, mass;
  warp_costs(cost, {depth.data(), path.data(), nullptr, nullptr, stopped.data()}, cam, cam, 4,
             filled, seen.data());
  warp_costs(cost, {depth.data(), path.data(), nullptr, nullptr, stopped.data()}, cam, cam, 4,
             plain);
  warp_costs(cost, {depth.data(), path.data(), nullptr, nullptr, ran.data()}, cam, cam, 4, mass,
             seen.data());
  std::vector<double> shorter;
  for (int r = 10; r < 50; ++r)
    for (int c = 50; c < 58; ++c) fresh[size_t(r) * n + size_t(c)] = c < 54 ? 3.0f : 0.5f;
  warp_costs(cost, {depth.data(), path.data(), nullptr, nullptr, stopped.data()}, cam, cam, 4,
             shorter, seen.data(), fresh.data());
  for (int r = 12; r < 48; ++r)
    for (int c = 51; c < 58; ++c) {
      const size_t i = size_t(r) * n + size_t(c);
      EXPECT_NEAR(filled[i], 10.0, 1e-4) << r << " " << c;
      EXPECT_NEAR(shorter[i], c < 54 ? 10.0 : 2.5, 1e-4) << r << " " << c;
      EXPECT_LT(plain[i], 1.0) << r << " " << c;
      EXPECT_LT(mass[i], 1.0) << r << " " << c;
    }
  for (int r = 12; r < 48; ++r)  // elsewhere as before
    for (int c = 12; c < 48; ++c) EXPECT_EQ(filled[size_t(r) * n + c], plain[size_t(r) * n + c]);
}

}  // namespace
}  // namespace pray
