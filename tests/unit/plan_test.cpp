// The frame planner (host/plan): planned frames, adapted from the last one,
// give the same entry buffers under every projection scheme (section 4.2).
#include <gtest/gtest.h>

#include "mesh/scenes.h"
#include "optics/transfer_function.h"
#include "plan/frame_planner.h"
#include "render/single_frame.h"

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
