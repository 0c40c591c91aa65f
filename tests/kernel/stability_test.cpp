// The stability suite (label kernel): every case where ray casters are known
// to fail, with the default method (watertight traversal) on the cpu and the
// opencl backends: no lost ray, no pixel error above the integrator's bound
// against the reference.  The per-method report is tests/tools/stability_report.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "stability_checks.h"
#include "test_support.h"

namespace pray {
namespace {

using stability::Case;

class Stability : public ::testing::TestWithParam<size_t> {};

TEST_P(Stability, DefaultMethodLosesNoRayAndMeetsItsBound) {
  const Case c = stability::cases()[GetParam()];
  SCOPED_TRACE(c.name + ": " + c.what);
  const TetMesh mesh = c.mesh();
  auto ref = make_reference_backend(2);
  auto cpu = make_cpu_backend(2);
  OpenClOptions o;
  auto cl = make_opencl_backend(o);
  const FrameResult r = stability::render_case(*ref, c, mesh, PRAY_INTEGRATOR_EXACT,
                                               PRAY_TRAVERSAL_WATERTIGHT, Precision::Double);
  EXPECT_EQ(r.counters.lost_rays, 0);
  ASSERT_GT(r.counters.rays, 100);
  for (Backend* b : {cpu.get(), cl.get()})
    stability::expect_default_meets_reference(*b, c, mesh, r);
}

// The vector-lanes traversal kernel (several rays per work-item, the common
// step as vector code, every other step redone by the scalar functions) must
// give bitwise what one ray per work-item gives, on exactly the cases where
// the redo paths run: ties on edges and vertices, slivers, edge-on faces,
// re-entries, scales, the opaque band; in vectors of the device's width and
// of the other widths the kernel is built for (8 floats: AVX2 devices, 4).
TEST_P(Stability, VectorLanesGiveWhatOneRayPerWorkItemGives) {
  const Case c = stability::cases()[GetParam()];
  SCOPED_TRACE(c.name + ": " + c.what);
  const TetMesh mesh = c.mesh();
  OpenClOptions o;
  o.vector_lanes = false;
  auto single = make_opencl_backend(o);
  o.vector_lanes = true;
  for (const int width : {0, 8, 4}) {
    o.lane_width = width;
    auto lanes = make_opencl_backend(o);
    for (const int integrator : {PRAY_INTEGRATOR_AUTO, PRAY_INTEGRATOR_CONSTANT}) {
      SCOPED_TRACE("lane width " + std::to_string(width) + ", integrator " +
                   std::to_string(integrator));
      const FrameResult a = stability::render_case(*lanes, c, mesh, integrator,
                                                   PRAY_TRAVERSAL_WATERTIGHT, Precision::Float);
      const FrameResult b = stability::render_case(*single, c, mesh, integrator,
                                                   PRAY_TRAVERSAL_WATERTIGHT, Precision::Float);
      ASSERT_GT(a.counters.rays, 0);
      EXPECT_EQ(a.buffers.image.rgba, b.buffers.image.rgba);
      EXPECT_EQ(a.buffers.steps, b.buffers.steps);
      EXPECT_EQ(a.buffers.path, b.buffers.path);
      EXPECT_EQ(a.buffers.status, b.buffers.status);
      EXPECT_EQ(a.buffers.entry, b.buffers.entry);
      EXPECT_EQ(a.buffers.last_entry, b.buffers.last_entry);
      EXPECT_EQ(a.buffers.path_before_last, b.buffers.path_before_last);
      EXPECT_EQ(a.counters.lost_rays, b.counters.lost_rays);
      EXPECT_EQ(a.counters.degenerate_rays, b.counters.degenerate_rays);
      EXPECT_EQ(a.counters.terminated_rays, b.counters.terminated_rays);
      EXPECT_EQ(a.counters.cheap_pieces, b.counters.cheap_pieces);
      EXPECT_EQ(a.counters.exact_pieces, b.counters.exact_pieces);
      EXPECT_EQ(a.counters.error_bound, b.counters.error_bound);
    }
  }
}

// The plane test loses rays that walk in circles around an edge or a vertex
// (docs/accuracy.md).  Such a walk must be found and stopped at the loop, on
// both backends that run it, not run on to the step cap (tets + 16 by
// default, where a lost ray cost more than all the others together).
TEST_P(Stability, PlaneWalksInCirclesStopAtTheLoop) {
  const Case c = stability::cases()[GetParam()];
  SCOPED_TRACE(c.name + ": " + c.what);
  const TetMesh mesh = c.mesh();
  auto cpu = make_cpu_backend(2);
  OpenClOptions o;
  auto cl = make_opencl_backend(o);
  const FrameResult w = stability::render_case(*cpu, c, mesh, PRAY_INTEGRATOR_CONSTANT,
                                               PRAY_TRAVERSAL_WATERTIGHT, Precision::Float);
  const uint32_t longest = *std::max_element(w.buffers.steps.begin(), w.buffers.steps.end());
  for (Backend* b : {cpu.get(), cl.get()}) {
    const FrameResult p = stability::render_case(*b, c, mesh, PRAY_INTEGRATOR_CONSTANT,
                                                 PRAY_TRAVERSAL_PLANE, Precision::Float);
    EXPECT_LE(*std::max_element(p.buffers.steps.begin(), p.buffers.steps.end()), 2 * longest + 64)
        << b->name() << ": " << p.counters.lost_rays << " lost rays";
  }
}

// Culling (--cull on, render/frame_context.h visible_submesh) on every case,
// with transfer functions that hide most of it: a threshold and thin bands
// on an empty background.  The walked sub-mesh's boundary faces (between a
// visible and a culled tet) meet the case's ties, slivers and re-entries;
// the picture must stay the whole mesh's, with no lost ray.
TEST_P(Stability, CullingKeepsThePicture) {
  const Case base = stability::cases()[GetParam()];
  SCOPED_TRACE(base.name + ": " + base.what);
  const TetMesh mesh = base.mesh();
  const std::string dir = test::temp_dir("stability-cull");
  const std::string tfs[] = {
      test::write_file(dir + "/threshold.txt", "0 0 0 0 0\n0.55 0 0 1 0\n0.7 0 1 0 3\n1 1 0 0 6\n"),
      test::write_file(dir + "/bands.txt",
                       "0.238 0 0 0 0\n0.25 0.1 0.4 1 40\n0.262 0 0 0 0\n0.738 0 0 0 0\n"
                       "0.75 1 0.3 0.1 40\n0.762 0 0 0 0\n")};
  auto cl = make_opencl_backend(OpenClOptions{});
  for (const std::string& tf : tfs) {
    Case c = base;
    c.tf = tf;
    FrameSpec spec;
    spec.density = c.density;
    const std::optional<TetMesh> visible =
        visible_submesh(mesh, make_frame_context(mesh, load_transfer_function(tf), spec));
    const TetMesh& walked = visible ? *visible : mesh;  // nothing: every tet visible
    const FrameResult whole = stability::render_case(*cl, c, mesh, PRAY_INTEGRATOR_AUTO,
                                                     PRAY_TRAVERSAL_WATERTIGHT, Precision::Float);
    const FrameResult culled = stability::render_case(*cl, c, walked, PRAY_INTEGRATOR_AUTO,
                                                      PRAY_TRAVERSAL_WATERTIGHT, Precision::Float);
    EXPECT_EQ(culled.counters.lost_rays, 0) << tf;
    EXPECT_LE(culled.counters.steps, whole.counters.steps) << tf;
    const auto e = stability::image_error(culled.buffers.image, whole.buffers.image);
    EXPECT_LE(e.rmse, 1e-5) << tf;
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, Stability, ::testing::Range<size_t>(0, stability::cases().size()),
                         [](const ::testing::TestParamInfo<size_t>& param) {
                           std::string n = stability::cases()[param.param].name;
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

// Silhouettes in the stability suite: CAD-like parts with round dimensions
// at axis-aligned views, pixel centres exactly in their side faces; the
// opencl backend (lanes and one ray per work-item, one and two devices,
// several regular tilings) covers exactly the reference's pixels, every
// pixel within the tolerance (docs/algorithms.md, "Coverage in float and
// double").
class StabilitySilhouette : public ::testing::TestWithParam<size_t> {};

TEST_P(StabilitySilhouette, OpenClCoversTheReferencePixels) {
  const Case c = stability::silhouette_cases()[GetParam()];
  SCOPED_TRACE(c.name);
  const TetMesh mesh = c.mesh();
  auto ref = make_reference_backend(2);
  const FrameResult r = stability::silhouette_reference(*ref, c, mesh);
  ASSERT_GT(r.counters.rays, 100);
  OpenClOptions o;
  o.devices = 2;
  auto lanes = make_opencl_backend(o);
  o.devices = 1;
  o.vector_lanes = false;
  auto single = make_opencl_backend(o);
  for (const int tiles : {1, 4, 7}) {
    stability::expect_same_coverage(*lanes, c, mesh, r, tiles);
    stability::expect_same_coverage(*single, c, mesh, r, tiles);
  }
}

INSTANTIATE_TEST_SUITE_P(Parts, StabilitySilhouette,
                         ::testing::Range<size_t>(0, stability::silhouette_cases().size()),
                         [](const ::testing::TestParamInfo<size_t>& param) {
                           return stability::silhouette_case_name(param.param);
                         });

}  // namespace
}  // namespace pray
