// tests/support/tolerance_checks.h — --tolerance E as a bound on every
// pixel (docs/accuracy.md, "The per-pixel tolerance"), asserted on whole
// scenes against the reference backend: shared by the unit label (cpu
// backend, lanes and one ray at a time) and the kernel label (opencl).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "mesh/scenes.h"
#include "stability_cases.h"

namespace pray::tolerance {

struct Scene {
  std::string mesh, tf;
  double density;
  ViewAngles angles;
};

// Bands and rainbow, thin and thick: the thick bands make the ray cross many
// opaque pieces near their bounds, the thin rainbow many faint ones.
inline std::vector<Scene> scenes() {
  return {{"shell:12", "bands", 6, {10, 30, 0}},
          {"cube:12", "bands", 30, {20, 40, 0}},
          {"cube:12", "rainbow", 1, {10, 30, 0}},
          {"cube:12", "rainbow", 20, {35, 15, 0}},
          {"post:10", "fire", 4, {70, 10, 0}}};
}

inline FrameSpec spec_of(const Scene& s, int integrator, Precision precision, double e) {
  FrameSpec spec;
  spec.angles = s.angles;
  spec.width = spec.height = 64;
  spec.tiles = 4;
  spec.tf = s.tf;
  spec.density = s.density;
  spec.integrator.kind = integrator;
  spec.integrator.tolerance = e;
  spec.cutoff = e / 10;  // apply_tolerance's default share
  spec.precision = precision;
  return spec;
}

// auto in float on `backend` against the reference (exact, double) for E in
// {1e-2, 1e-3, 1e-4}: the same pixels covered, every pixel within E, the
// reported bound within E and above the error (rounding aside).  Returns the
// largest error over E seen, for the callers' non-vacuity check.
inline double expect_pixels_within_tolerance(Backend& backend, Backend& reference) {
  double worst = 0;
  for (const Scene& s : scenes()) {
    const TetMesh mesh = build_mesh(make_scene(s.mesh));
    const FrameResult ref =
        render_frame(reference, mesh, spec_of(s, PRAY_INTEGRATOR_EXACT, Precision::Double, 1e-3));
    for (const double e : {1e-2, 1e-3, 1e-4}) {
      SCOPED_TRACE(s.mesh + " " + s.tf + " density " + std::to_string(s.density) + " E " +
                   std::to_string(e) + " on " + backend.name());
      const FrameResult f =
          render_frame(backend, mesh, spec_of(s, PRAY_INTEGRATOR_AUTO, Precision::Float, e));
      EXPECT_EQ(f.counters.lost_rays, 0);
      double max_err = 0;
      int covered_differ = 0;
      for (size_t p = 0; p < f.buffers.status.size(); ++p) {
        covered_differ +=
            (f.buffers.status[p] & PRAY_RAY_ENTERED) != (ref.buffers.status[p] & PRAY_RAY_ENTERED);
        for (int c = 0; c < 4; ++c)
          max_err = std::max(max_err, std::fabs(double(f.buffers.image.rgba[4 * p + c]) -
                                                ref.buffers.image.rgba[4 * p + c]));
      }
      EXPECT_EQ(covered_differ, 0);
      EXPECT_LE(max_err, e);
      EXPECT_LE(f.counters.error_bound, e * (1 + 1e-5));
      EXPECT_LE(max_err, f.counters.error_bound + 2e-5);  // the bound holds the error
      worst = std::max(worst, max_err / e);
    }
  }
  return worst;
}

}  // namespace pray::tolerance
