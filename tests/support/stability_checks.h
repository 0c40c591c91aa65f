// tests/support/stability_checks.h — what the stability suite asserts of the
// default method against the reference, shared by the kernel label's suite
// (tests/kernel/stability_test.cpp) and its sweep (tests/slow).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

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

// Silhouettes (docs/algorithms.md, "Coverage in float and double"): the
// default method (auto, float) at the default tolerance on `backend` covers
// exactly the pixels the reference covers, and every pixel is within that
// tolerance of it; `tiles` regular tiles.
inline void expect_same_coverage(Backend& backend, const Case& c, const TetMesh& mesh,
                                 const FrameResult& reference, int tiles) {
  FrameSpec spec;
  spec.angles = c.angles;
  spec.width = spec.height = c.size;
  spec.tiles = tiles;
  spec.tf = c.tf;
  spec.density = c.density;
  const FrameResult f = render_frame(backend, mesh, spec);
  EXPECT_EQ(f.counters.lost_rays, 0) << backend.name();
  int differ = 0;
  double worst = 0;
  for (size_t p = 0; p < f.buffers.status.size(); ++p) {
    differ += (f.buffers.status[p] & PRAY_RAY_ENTERED) !=
              (reference.buffers.status[p] & PRAY_RAY_ENTERED);
    for (int k = 0; k < 4; ++k)
      worst = std::max(worst, double(std::fabs(f.buffers.image.rgba[4 * p + k] -
                                               reference.buffers.image.rgba[4 * p + k])));
  }
  EXPECT_EQ(differ, 0) << backend.name() << ", tiles " << tiles;
  EXPECT_EQ(f.counters.rays, reference.counters.rays) << backend.name() << ", tiles " << tiles;
  EXPECT_LE(worst, spec.integrator.tolerance) << backend.name() << ", tiles " << tiles;
}

// The reference of a silhouette case (exact integrator, double).
inline FrameResult silhouette_reference(Backend& reference, const Case& c, const TetMesh& mesh) {
  FrameSpec spec;
  spec.angles = c.angles;
  spec.width = spec.height = c.size;
  spec.tiles = 4;
  spec.tf = c.tf;
  spec.density = c.density;
  spec.integrator.kind = PRAY_INTEGRATOR_EXACT;
  spec.precision = Precision::Double;
  return render_frame(reference, mesh, spec);
}

}  // namespace pray::stability
