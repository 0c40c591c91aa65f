// The stability suite swept (label slow, tools/test.sh --slow): every case of
// tests/support/stability_cases.cpp seen from more views and at more sizes
// than the kernel label's one view a case, so that a pixel centre meets each
// case's edges, vertices and coplanar faces in more ways: the default method
// on the cpu and opencl backends loses no ray and stays within the exact
// integrator's bound of the reference.  The kernel label's
// Stability.DefaultMethodLosesNoRayAndMeetsItsBound covers the same path at
// one view; this adds the sweep.
#include <gtest/gtest.h>

#include "stability_checks.h"

namespace pray {
namespace {

using stability::Case;

// Views added to each case's own: the axis-aligned ones (ties on every grid
// line), a diagonal and two oblique ones; sizes whose pixel grids fall
// differently on the meshes' dyadic coordinates.
const ViewAngles kViews[] = {{0, 0, 0}, {90, 0, 0}, {0, 90, 0}, {45, 45, 0}, {12, 71, 33}};
const int kSizes[] = {64, 127, 256};

class StabilitySweep : public ::testing::TestWithParam<size_t> {};

TEST_P(StabilitySweep, DefaultMethodLosesNoRayAtAnyView) {
  const Case base = stability::cases()[GetParam()];
  const TetMesh mesh = base.mesh();
  auto ref = make_reference_backend(2);
  auto cpu = make_cpu_backend(2);
  std::unique_ptr<Backend> cl;
  try {
    cl = make_opencl_backend(OpenClOptions{});
  } catch (const BackendUnavailable&) {  // a build or machine without OpenCL: cpu only
  }
  for (const ViewAngles& view : kViews)
    for (const int size : kSizes) {
      Case c = base;
      c.angles = view;
      if (c.has_camera) c.camera = orbit(base.camera, view.ry);  // perspective: orbit the eye
      c.size = size;
      SCOPED_TRACE(c.name + " at " + std::to_string(view.rx) + "," + std::to_string(view.ry) + "," +
                   std::to_string(view.rz) + ", " + std::to_string(size) + "^2");
      const FrameResult r = stability::render_case(*ref, c, mesh, PRAY_INTEGRATOR_EXACT,
                                                   PRAY_TRAVERSAL_WATERTIGHT, Precision::Double);
      EXPECT_EQ(r.counters.lost_rays, 0);
      for (Backend* b : {cpu.get(), cl.get()})
        if (b) stability::expect_default_meets_reference(*b, c, mesh, r);
    }
}

INSTANTIATE_TEST_SUITE_P(Cases, StabilitySweep,
                         ::testing::Range<size_t>(0, stability::cases().size()),
                         [](const ::testing::TestParamInfo<size_t>& param) {
                           std::string n = stability::cases()[param.param].name;
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

}  // namespace
}  // namespace pray
