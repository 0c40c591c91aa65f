// The cpu backend's SIMD lanes (host/render/cpu/ray_lanes.h) against its
// one-ray walk (pray_trace_ray): bitwise the same images, costs, statuses,
// entries and counters, on every case of the stability suite (ties on edges
// and vertices, slivers, edge-on faces, re-entries, scales, the opaque band),
// with the constant and auto integrators, and on every vector target of this
// CPU that the build compiled and the dispatch can pick (AVX3 and AVX2 on an
// AVX-512 machine in a build without -march=native; with it, the targets from
// its own up).
#include "render/cpu/ray_lanes.h"

#include <gtest/gtest.h>
#ifdef PRAY_WITH_HWY
#include <hwy/targets.h>
#endif

#include <cstdlib>
#include <string>
#include <vector>

#include "mesh/mesh.h"
#include "mesh/scenes.h"
#include "render/single_frame.h"
#include "stability_cases.h"

namespace pray {
namespace {

void expect_same(const FrameResult& a, const FrameResult& b, const std::string& what) {
  ASSERT_GT(a.counters.rays, 0) << what;
  EXPECT_EQ(a.buffers.image.rgba, b.buffers.image.rgba) << what;
  EXPECT_EQ(a.buffers.steps, b.buffers.steps) << what;
  EXPECT_EQ(a.buffers.path, b.buffers.path) << what;
  EXPECT_EQ(a.buffers.status, b.buffers.status) << what;
  EXPECT_EQ(a.buffers.entry, b.buffers.entry) << what;
  EXPECT_EQ(a.buffers.last_entry, b.buffers.last_entry) << what;
  EXPECT_EQ(a.buffers.path_before_last, b.buffers.path_before_last) << what;
  EXPECT_EQ(a.counters.steps, b.counters.steps) << what;
  EXPECT_EQ(a.counters.lost_rays, b.counters.lost_rays) << what;
  EXPECT_EQ(a.counters.degenerate_rays, b.counters.degenerate_rays) << what;
  EXPECT_EQ(a.counters.terminated_rays, b.counters.terminated_rays) << what;
  EXPECT_EQ(a.counters.cheap_pieces, b.counters.cheap_pieces) << what;
  EXPECT_EQ(a.counters.exact_pieces, b.counters.exact_pieces) << what;
  EXPECT_EQ(a.counters.error_bound, b.counters.error_bound) << what;
}

// Every vector target with an FMA that this CPU runs, each forced in turn
// (Highway's test hook), then the dispatch's own choice again.
template <class Body>
void for_each_lane_target(Body&& body) {
#ifdef PRAY_WITH_HWY
  const int64_t supported = hwy::SupportedTargets();
  int ran = 0;
  for (int64_t t : {int64_t(HWY_AVX3), int64_t(HWY_AVX2)}) {
    if (!(supported & t)) continue;
    hwy::SetSupportedTargetsForTest(t);
    if (ray_lanes_width() > 0) {
      body(ray_lanes_target() + " x" + std::to_string(ray_lanes_width()));
      ++ran;
    }
  }
  hwy::SetSupportedTargetsForTest(0);
  if (ran == 0 && ray_lanes_width() > 0) body(ray_lanes_target());
#else
  if (ray_lanes_width() > 0) body(ray_lanes_target());
#endif
}

TEST(RayLanes, CoverTheFastFramesOnly) {
  EXPECT_TRUE(ray_lanes_cover(PRAY_INTEGRATOR_AUTO, PRAY_TRAVERSAL_WATERTIGHT));
  EXPECT_TRUE(ray_lanes_cover(PRAY_INTEGRATOR_CONSTANT, PRAY_TRAVERSAL_WATERTIGHT));
  EXPECT_FALSE(ray_lanes_cover(PRAY_INTEGRATOR_EXACT, PRAY_TRAVERSAL_WATERTIGHT));
  EXPECT_FALSE(ray_lanes_cover(PRAY_INTEGRATOR_AUTO, PRAY_TRAVERSAL_PLANE));
}

TEST(RayLanes, SwitchedOffByTheEnvironment) {
  if (ray_lanes_width() == 0) GTEST_SKIP() << "no vector target with FMA on this CPU";
  setenv("PRAY_CPU_LANES", "0", 1);
  EXPECT_EQ(ray_lanes_width(), 0);
  EXPECT_EQ(ray_lanes_target(), "");
  unsetenv("PRAY_CPU_LANES");
  EXPECT_GE(ray_lanes_width(), 4);
}

class RayLanesStability : public ::testing::TestWithParam<size_t> {};

TEST_P(RayLanesStability, LanesGiveWhatOneRayAtATimeGives) {
  if (ray_lanes_width() == 0) GTEST_SKIP() << "no vector target with FMA on this CPU";
  const stability::Case c = stability::cases()[GetParam()];
  SCOPED_TRACE(c.name + ": " + c.what);
  const TetMesh mesh = c.mesh();
  auto single = make_cpu_backend(2, false);
  for (const int integrator : {PRAY_INTEGRATOR_AUTO, PRAY_INTEGRATOR_CONSTANT}) {
    const FrameResult b = stability::render_case(*single, c, mesh, integrator,
                                                 PRAY_TRAVERSAL_WATERTIGHT, Precision::Float);
    for_each_lane_target([&](const std::string& target) {
      auto lanes = make_cpu_backend(2, true);
      const FrameResult a = stability::render_case(*lanes, c, mesh, integrator,
                                                   PRAY_TRAVERSAL_WATERTIGHT, Precision::Float);
      expect_same(a, b, target + " integrator " + std::to_string(integrator));
    });
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, RayLanesStability,
                         ::testing::Range<size_t>(0, stability::cases().size()),
                         [](const ::testing::TestParamInfo<size_t>& param) {
                           std::string n = stability::cases()[param.param].name;
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

// The paths the stability cases reach rarely: rays cut off by opacity in the
// vector step (a dense volume), many control points crossed (bands), tiles
// whose rays outnumber the lanes many times over (lanes refilled), at
// general views and along the grid (a tie on every step).
TEST(RayLanes, TerminationCrossingsAndRefills) {
  if (ray_lanes_width() == 0) GTEST_SKIP() << "no vector target with FMA on this CPU";
  const TetMesh mesh = build_mesh(make_scene("shell:10"));
  struct Variant {
    std::string tf;
    double density;
    ViewAngles angles;
  };
  const std::vector<Variant> variants = {
      {"bands", 1.0, {20, 40, 0}}, {"rainbow", 40.0, {10, 70, 5}}, {"fire", 2.0, {0, 0, 0}}};
  auto single = make_cpu_backend(1, false);
  for (const Variant& v : variants) {
    for (const int integrator : {PRAY_INTEGRATOR_AUTO, PRAY_INTEGRATOR_CONSTANT}) {
      FrameSpec spec;
      spec.angles = v.angles;
      spec.width = spec.height = 80;
      spec.tiles = 3;
      spec.tf = v.tf;
      spec.density = v.density;
      spec.integrator.kind = integrator;
      const FrameResult b = render_frame(*single, mesh, spec);
      for_each_lane_target([&](const std::string& target) {
        auto lanes = make_cpu_backend(1, true);
        expect_same(render_frame(*lanes, mesh, spec), b,
                    target + " " + v.tf + " integrator " + std::to_string(integrator));
      });
    }
  }
}

}  // namespace
}  // namespace pray
