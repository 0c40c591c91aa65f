// Silhouettes: float and double cover the same pixels.  CAD-like parts with
// round dimensions at axis-aligned views put pixel centres exactly in their
// side faces; the cpu backend (lanes and one ray at a time, 1 and 3 threads,
// several regular tilings) covers exactly the reference's pixels and stays
// within the tolerance of it everywhere (docs/algorithms.md, "Coverage in
// float and double").
#include <gtest/gtest.h>

#include <cctype>

#include "stability_checks.h"

namespace pray {
namespace {

class Silhouette : public ::testing::TestWithParam<size_t> {};

TEST_P(Silhouette, CpuCoversTheReferencePixels) {
  const stability::Case c = stability::silhouette_cases()[GetParam()];
  SCOPED_TRACE(c.name);
  const TetMesh mesh = c.mesh();
  auto ref = make_reference_backend(2);
  const FrameResult r = stability::silhouette_reference(*ref, c, mesh);
  ASSERT_GT(r.counters.rays, 100);
  EXPECT_EQ(r.counters.lost_rays, 0);
  auto lanes = make_cpu_backend(3, true);
  auto single = make_cpu_backend(1, false);
  for (const int tiles : {1, 4, 7}) {
    stability::expect_same_coverage(*lanes, c, mesh, r, tiles);
    stability::expect_same_coverage(*single, c, mesh, r, tiles);
  }
}

INSTANTIATE_TEST_SUITE_P(Parts, Silhouette,
                         ::testing::Range<size_t>(0, stability::silhouette_cases().size()),
                         [](const ::testing::TestParamInfo<size_t>& param) {
                           return stability::silhouette_case_name(param.param);
                         });

}  // namespace
}  // namespace pray
