// The frame planner (host/plan): planned frames, adapted from the last one,
// give the same entry buffers under every projection scheme (section 4.2).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "mesh/scenes.h"
#include "optics/transfer_function.h"
#include "plan/estimate_warp.h"
#include "plan/frame_planner.h"
#include "render/frame_cells.h"
#include "render/projection.h"
#include "render/single_frame.h"
#include "screen/entry_depth.h"
#include "screen/visibility.h"
#include "test_support.h"
#include "view/camera.h"

namespace pray {
namespace {

// A rendered frame's cells as its plan asks for them, every tile's (a
// leader measures its own tiles the same way: render/frame_cells.h).
CellFrame measure(const FrameBuffers& b, const FrameContext& ctx, const FramePlan& plan) {
  CellFrame cells;
  cells.reset(plan.cells, ctx.camera, plan.warp_inputs, plan.path_cost);
  add_frame_cells(b, ctx, plan.tiles, cells);
  return cells;
}

// The depths the cells take from each ray's entry faces: the memo of the
// last face gives the bits a fresh lookup gives, pixel after pixel (runs of
// one face, faces that alternate, codes that name no face).
TEST(Planner, EntryDepthsOfTheLastFaceAreTheFreshOnes) {
  const TetMesh mesh = build_mesh(make_scene("shell:10"));
  FrameSpec spec;
  spec.angles = {20, 40, 0};
  spec.width = 96, spec.height = 80;
  const Camera camera = fit_camera(mesh, spec.angles, spec.width, spec.height);
  auto cpu = make_cpu_backend(2);
  const FrameResult r = render_frame(*cpu, mesh, spec);
  const EntryDepths depths(mesh, camera);
  EntryDepths::Face first, last;
  size_t seen = 0, runs = 0;
  int32_t before = -1;
  for (int row = 0; row < 80; ++row)
    for (int col = 0; col < 96; ++col) {
      const size_t i = size_t(row) * 96 + size_t(col);
      for (const int32_t code : {r.buffers.entry[i], r.buffers.last_entry[i], int32_t(-1)}) {
        const float want = depths.at(code, col, row);
        const float got = depths.at(code, col, row, code == r.buffers.entry[i] ? first : last);
        ASSERT_TRUE(std::isnan(want) ? std::isnan(got) : want == got) << col << " " << row;
      }
      if (r.buffers.entry[i] >= 0) ++seen, runs += r.buffers.entry[i] != before;
      before = r.buffers.entry[i];
    }
  EXPECT_GT(seen, 1000u);
  EXPECT_LT(runs, seen / 2);  // the memo is taken: most pixels share the last pixel's face
}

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
  CellFrame cells = measure(warm, ctx, p0);
  planner.observe(cells);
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
    plans.push_back(&planner.plan(size, size, devices, {}, &cameras.back(), &mesh));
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
    if (!spans)  // every ray as one span from its entry
      std::fill(r.buffers.path_before_last.begin(), r.buffers.path_before_last.end(), 0.0f);
    CellFrame cells = measure(r.buffers, ctx, plan);
    const FrameObservation seen = planner.observe(cells);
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
  CellFrame seen;
  seen.reset(po.cell_grid(64, 64, 2), centred_screen(64), false, false);
  two_ahead.observe(seen);
  seen.reset(po.cell_grid(64, 64, 2), centred_screen(64), false, false);
  two_ahead.observe(seen);
  EXPECT_THROW(two_ahead.observe(seen), std::logic_error);  // a frame never planned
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

// The estimate's grain follows the cap on tiles, not the image: the cells
// of a 4096^2 frame for 64 devices are as many as those of a 1024^2 one
// (the planning grows with cells and tiles, not pixels), never smaller
// than the quadtree's smallest tile.
TEST(Planner, CellsGrowWithTheTilesNotThePixels) {
  const PlannerOptions po;
  const CellGrid small = po.cell_grid(1024, 1024, 64), large = po.cell_grid(4096, 4096, 64);
  EXPECT_EQ(small.side, 4);
  EXPECT_EQ(large.count(), small.count());
  EXPECT_EQ(large.side, 4 * small.side);
  EXPECT_LE(po.cell_grid(4096, 4096, 1).side, po.max_cell_side);
  EXPECT_EQ(po.cell_grid(100, 60, 512).side, po.min_cell_side);
}

// A ray the opacity cut-off stopped costs what reaching the cut-off costs:
// zoomed in 3x (each old cell's rays now spread over 9 cells), stopped rays
// keep their cost per ray, so a cell costs the same as before, while rays
// that ran to their end spread their cost as mass (the total kept).
TEST(Planner, StoppedRaysMoveAsValuesAndTheOthersAsMass) {
  const int n = 60;
  const Camera from = centred_screen(n);
  Camera to = from;
  to.scale = 3;
  const CellGrid grid{n, n, 4};
  CellFrame stopped, ran;
  stopped.reset(grid, from, true, false);
  ran.reset(grid, from, true, false);
  for (int r = 20; r < 40; ++r)  // the centre third, which fills the zoomed view
    for (int c = 20; c < 40; ++c) {
      PixelRay p;
      p.col = c, p.row = r, p.steps = 10, p.path = 0, p.entry_depth = 0;
      p.last_depth = NAN;
      p.status = PRAY_RAY_ENTERED;
      ran.add(p);
      p.status = PRAY_RAY_ENTERED | PRAY_RAY_TERMINATED;
      stopped.add(p);
    }
  std::vector<double> as_value, as_mass;
  warp_cells(stopped, to, grid, 4, nullptr, as_value);
  warp_cells(ran, to, grid, 4, nullptr, as_mass);
  double mass = 0;
  for (int r = 1; r < grid.rows() - 1; ++r)  // away from the view's edge
    for (int c = 1; c < grid.cols() - 1; ++c) {
      const size_t i = size_t(r) * size_t(grid.cols()) + size_t(c);
      ASSERT_NEAR(as_value[i], 16 * 10.0, 1e-6) << r << " " << c;
      mass += as_mass[i];
    }
  double total = 0;
  for (const double v : as_mass) total += v;
  EXPECT_NEAR(total, 400 * 10.0, 1e-6);  // mass kept: 20 x 20 rays of 10
  // spread evenly: each old cell's rays over the 3 x 3 cells it now covers
  for (int r = 2; r < grid.rows() - 2; ++r)
    for (int c = 2; c < grid.cols() - 2; ++c)
      EXPECT_NEAR(as_mass[size_t(r) * size_t(grid.cols()) + size_t(c)], 4000.0 / 169, 8) << r << c;
}

// The planner sees the screen in cells: which pixels the new camera's rays
// will enter (the cells' covered pixels add up to the rays the frame
// entered, within the sampling's error), and the strip a turn brings into
// view, none while the same faces stay in view.
TEST(Planner, CoveredAndNewlySeenCellsAreThoseOfTheRays) {
  const TetMesh mesh = build_mesh(make_scene("cube:4"));
  const int n = 96;
  const Camera front = fit_camera(mesh, {0, 0, 0}, n, n);
  const Camera turned = fit_camera(mesh, {0, 10, 0}, n, n);
  const Camera more = fit_camera(mesh, {0, 12, 0}, n, n);
  const CellGrid grid{n, n, 4};
  CellVisibility seen, none;
  visible_cells(mesh, front, turned, grid, seen, 2);
  FrameContext ctx = make_frame_context(mesh, load_transfer_function("rainbow"), FrameSettings{});
  ctx.camera = turned;
  auto cpu = make_cpu_backend(1);
  FrameResult r;
  r.buffers.resize(n, n);
  cpu->render(ctx, {Tile{0, 0, n, n}}, {{0}}, r.buffers, r.counters);
  double covered = 0, entered = 0, strip = 0, wrong = 0;
  for (size_t cell = 0; cell < grid.count(); ++cell) {
    const Tile t = grid.rect(cell);
    double rays = 0;
    for (int y = t.y0; y < t.y1; ++y)
      for (int x = t.x0; x < t.x1; ++x) rays += (r.buffers.status[size_t(y) * n + x] & 1) != 0;
    covered += seen.covered[cell], entered += rays, strip += seen.newly_seen[cell];
    wrong += std::fabs(seen.covered[cell] - rays);
    EXPECT_LE(seen.newly_seen[cell], seen.covered[cell]);
    if (seen.newly_seen[cell] > 0) {
      EXPECT_GT(seen.fresh_path[cell], 0) << cell;
    }
  }
  EXPECT_GT(entered, 0);
  EXPECT_NEAR(covered, entered, 0.04 * entered);  // 2 x 2 samples a cell
  EXPECT_LT(wrong, 0.1 * entered);                // the silhouette's cells, sampled
  // the side face: the cube's depth (a fit's 2 units) times sin 10 deg, in
  // pixels, along its height
  const double width = 2 * turned.scale * std::sin(10 * M_PI / 180);
  EXPECT_GT(strip, 0.7 * width * 2 * turned.scale);
  EXPECT_LT(strip, 1.3 * width * 2 * turned.scale);
  visible_cells(mesh, turned, more, grid, none, 1);
  for (const float f : none.newly_seen) EXPECT_EQ(f, 0.0f);
}

// The screen visibility worked out ahead (FramePlanner::prepare, while the
// frame before renders) is taken by the plan it was made for and gives that
// plan's tiles and costs bitwise; with --pipeline's lag 2, two wait at once
// (the next serial plan's and the first plan ahead's).
TEST(Planner, APreparedVisibilityIsTakenAndChangesNothing) {
  const TetMesh mesh = build_mesh(make_scene("shell:16"));
  auto cpu = make_cpu_backend(2);
  FrameContext ctx = make_frame_context(mesh, load_transfer_function("rainbow"), FrameSettings{});
  const int size = 96;
  Camera cameras[3];
  for (int f = 0; f < 3; ++f) cameras[f] = fit_camera(mesh, {20, 30 + 3.0 * f, 0}, size, size);
  for (const int lag : {1, 2}) {
    SCOPED_TRACE("lag " + std::to_string(lag));
    PlannerOptions po;
    po.virtual_devices = 16;
    po.lag = lag;
    FramePlanner ahead(po), alone(po);
    std::vector<const FramePlan*> got, want;
    const auto observe_both = [&](int f) {
      ctx.camera = cameras[f];
      ctx.quadtree = &want[size_t(f)]->quadtree;
      FrameBuffers b;
      b.resize(size, size);
      FrameCounters c;
      cpu->render(ctx, want[size_t(f)]->tiles, want[size_t(f)]->assignment, b, c);
      CellFrame one = measure(b, ctx, *want[size_t(f)]), two = one;
      ahead.observe(one);
      alone.observe(two);
    };
    got.push_back(&ahead.plan(size, size, 2, {}, &cameras[0], &mesh));
    want.push_back(&alone.plan(size, size, 2, {}, &cameras[0], &mesh));
    ahead.prepare(cameras[0], cameras[1], &mesh, size, size, 2);
    if (lag == 2) ahead.prepare(cameras[0], cameras[2], &mesh, size, size, 2);
    observe_both(0);
    for (int f = 1; f < 3; ++f) {
      if (lag == 1 && f == 2) ahead.prepare(cameras[1], cameras[2], &mesh, size, size, 2);
      if (lag == 1 && f == 2) observe_both(1);
      got.push_back(&ahead.plan(size, size, 2, {}, &cameras[f], &mesh));
      want.push_back(&alone.plan(size, size, 2, {}, &cameras[f], &mesh));
      EXPECT_TRUE(got.back()->visibility_prepared) << f;
      EXPECT_FALSE(want.back()->visibility_prepared) << f;
      EXPECT_EQ(got.back()->costs, want.back()->costs) << f;
      EXPECT_EQ(got.back()->assignment, want.back()->assignment) << f;
    }
  }
}

// The planning a frame's devices wait for (times_ms.plan_critical): all of
// a plan made between frames; with --pipeline, of a plan made while the
// frame before rendered, only what it took past that render: here none,
// every render starting 400 ms late (PRAY_FAULT=late@0) while the next
// plan is made meanwhile.
TEST(Planner, TheCriticalPlanningIsWhatTheDevicesWaitFor) {
  const std::string dir = test::temp_dir("plan-critical");
  for (const bool pipeline : {false, true}) {
    SCOPED_TRACE(pipeline ? "pipelined" : "serial");
    const auto r = test::run_pray(
        "render --scene cube:16 --backend cpu --devices 2 --virtual-devices 8 --size 64 "
        "--frames 4 --stride 2 --quiet --stats " +
            dir + "/s.json" + (pipeline ? " --pipeline" : ""),
        "PRAY_FAULT=late@0");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto frames = nlohmann::json::parse(test::read_file(dir + "/s.json"))["frames"];
    ASSERT_EQ(frames.size(), 4u);
    for (size_t f = 0; f < frames.size(); ++f) {
      const auto& t = frames[f]["times_ms"];
      EXPECT_GT(t["decomposition"].get<double>(), 0.0) << f;
      if (pipeline && f >= 2) {  // planned while frame f-1 rendered
        EXPECT_EQ(t["plan_critical"].get<double>(), 0.0) << f;
        EXPECT_GT(frames[f - 1]["plan_ahead_ms"].get<double>(), 0.0) << f;
      } else {
        EXPECT_DOUBLE_EQ(t["plan_critical"].get<double>(),
                         t["decomposition"].get<double>() + t["distribution"].get<double>())
            << f;
      }
    }
  }
}

}  // namespace
}  // namespace pray
