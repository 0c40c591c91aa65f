// --tolerance E bounds every pixel on the opencl backend too: its vector
// lanes kernel and one ray per work-item (tests/support/tolerance_checks.h).
#include <gtest/gtest.h>

#include "tolerance_checks.h"

namespace pray {
namespace {

TEST(PixelTolerance, OpenClBackendHoldsEveryPixelToE) {
  auto ref = make_reference_backend(2);
  OpenClOptions o;
  auto lanes = make_opencl_backend(o);
  o.vector_lanes = false;
  auto single = make_opencl_backend(o);
  const double worst = std::max(tolerance::expect_pixels_within_tolerance(*lanes, *ref),
                                tolerance::expect_pixels_within_tolerance(*single, *ref));
  EXPECT_GT(worst, 0.2);
}

}  // namespace
}  // namespace pray
