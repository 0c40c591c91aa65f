// tests/support/stability_checks.h — what the stability suite asserts of the
// default method against the reference, shared by the kernel label's suite
// (tests/kernel/stability_test.cpp) and its sweep (tests/slow).
#pragma once

#include <gtest/gtest.h>

#include "stability_cases.h"

namespace pray::stability {

// The default method (watertight walk, exact integrator, float) on `backend`
// loses no ray, covers the reference's rays (float and double may disagree
// on a silhouette pixel that is exactly tangent) and stays within the exact
// integrator's bound: float rounding and the 1e-4 opacity cut-off; a lost or
// wrongly walked segment shows far above it.
inline void expect_default_meets_reference(Backend& backend, const Case& c, const TetMesh& mesh,
                                           const FrameResult& reference) {
  const FrameResult f = render_case(backend, c, mesh, PRAY_INTEGRATOR_EXACT,
                                    PRAY_TRAVERSAL_WATERTIGHT, Precision::Float);
  EXPECT_EQ(f.counters.lost_rays, 0) << backend.name();
  EXPECT_NEAR(double(f.counters.rays), double(reference.counters.rays),
              1e-3 * double(reference.counters.rays) + 1)
      << backend.name();
  const auto e = image_error(f.buffers.image, reference.buffers.image);
  EXPECT_LT(e.max_abs, 2e-3) << backend.name();
  EXPECT_LT(e.rmse, 1e-4) << backend.name();
}

}  // namespace pray::stability
