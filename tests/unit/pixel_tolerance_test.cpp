// --tolerance E bounds every pixel's RGBA error against the exact integral
// (docs/accuracy.md, "The per-pixel tolerance"): whole scenes on the cpu
// backend, its vector lanes and one ray at a time, against the reference.
#include <gtest/gtest.h>

#include "tolerance_checks.h"

namespace pray {
namespace {

TEST(PixelTolerance, CpuBackendHoldsEveryPixelToE) {
  auto ref = make_reference_backend(2);
  auto lanes = make_cpu_backend(2, true);
  auto single = make_cpu_backend(2, false);
  const double worst = std::max(tolerance::expect_pixels_within_tolerance(*lanes, *ref),
                                tolerance::expect_pixels_within_tolerance(*single, *ref));
  // Not vacuous: some scene's worst pixel comes within 5x of E.
  EXPECT_GT(worst, 0.2);
}

}  // namespace
}  // namespace pray
