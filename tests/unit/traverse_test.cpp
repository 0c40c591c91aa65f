// tests/unit/traverse_test.cpp — the traversal step's fallback exit
// (kernels/shared/traverse.h), which no render reaches.
//
// Why no render reaches it: the step leaves through the face whose rule
// fires on the signs sigma_x = orient(d, x, p) of the fourth vertex d
// against the entry face's a, b, c; only a constant triple (all left or all
// right) falls to the fallback.  All left means a, b and c all lie strictly
// on one side of the line through p and d.  The ray entered the face with
// p strictly inside it (every edge value of the face left), and no line
// through a point strictly inside a triangle has all three corners on one
// side.  So with signs of one consistent configuration (predicates.h: exact
// for the given relative coordinates, ties broken by one perturbation) a
// constant triple cannot happen, whatever the tet's shape or orientation.
// The signs are exact while the products of two relative screen
// coordinates stay finite (|u| < 2^63 in float); view/camera.cpp refuses a
// view that puts the mesh more than 2^40 pixels out, and the projection
// enters a ray only through faces its entry test accepts.  What is left is
// a ray state those guards would have kept out: built here directly, an
// overflowed one (a camera past the bound) and one entered through a face
// that does not hold its pixel (a corrupt entry list).  The fallback's
// contract: the ray is flagged degenerate, moves through the candidate
// whose smallest weight is largest with negative weights clamped, and
// every value stays finite.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "mesh/scenes.h"
#include "optics/transfer_function.h"
#include "render/frame_context.h"
#include "render/tile_worker.h"
#include "render/traverse_params.h"
#include "util/kernel_math.h"

namespace pray {
namespace {

// One tet, all neighbours outside; screen vertices (x, y, z, s) by id.
struct OneTet {
  std::vector<PrayTet> tets{PrayTet{{0, 1, 2, 3}, {-1, -1, -1, -1}}};
  std::vector<float> sv;
};

// The step from entry face 3 of tet 0 at (px, py); the expected exit slot
// computed as the fallback's rule says.
struct Stepped {
  km::PrayRay_f before{}, after{};
  int where = -1, degenerate = 0;
  float len = 0, s_from = 0, s_to = 0;
};

Stepped step(const OneTet& m, float px, float py) {
  Stepped s;
  km::pray_ray_enter_f(&s.before, m.tets.data(), m.sv.data(), 3, px, py);
  s.after = s.before;
  s.where = km::pray_ray_step_f(&s.after, m.tets.data(), m.sv.data(), px, py, &s.len, &s.s_from,
                                &s.s_to, &s.degenerate);
  return s;
}

TEST(TraverseFallback, AnOverflowedRayIsFlaggedAndStaysFinite) {
  // Every relative screen coordinate beyond 2^64 pixels: each product of
  // two overflows float, every edge value is NaN, and no exit rule fires.
  OneTet m;
  m.sv = {-1e20f, -1e20f, 1, 0.1f, 1e20f, -1e20f, 1, 0.2f,
          0,      1e20f,  1, 0.3f, 3e19f, -3e19f, 0, 0.4f};
  const Stepped s = step(m, 0.5f, 0.5f);
  EXPECT_EQ(s.degenerate, 1);
  EXPECT_EQ(s.where, PRAY_STEP_EXITED);
  EXPECT_TRUE(std::isfinite(s.len));
  EXPECT_GE(s.len, 0.0f);
  EXPECT_TRUE(std::isfinite(s.s_from));
  EXPECT_TRUE(std::isfinite(s.s_to));
  for (const float w : s.after.lam) EXPECT_EQ(w, 0.0f);  // NaN weights clamped to 0
  // The whole ray: entered, degenerate, nothing non-finite accumulated.
  const TetMesh cube = build_mesh(make_scene("cube:2"));
  const FrameContext ctx =
      make_frame_context(cube, load_transfer_function("rainbow"), FrameSettings{});
  const PrayTraverseParams_f params = traverse_params<float>(ctx);
  const km::PrayOptics_f optics =
      km::pray_params_optics_f(&params, ctx.tf.data(), ctx.preintegration.data());
  km::PrayLens_f lens{};
  km::PrayAccum_f acc = km::pray_accum_init_f();
  const int entries[] = {3};
  int steps = 0, last = 0;
  float path = 0, before_last = 0;
  const unsigned status = km::pray_trace_ray_f(
      m.tets.data(), m.sv.data(), nullptr, entries, 1, 0.5f, 0.5f, &optics, &lens,
      PRAY_TRAVERSAL_WATERTIGHT, 1e-4f, 100, &acc, &steps, &path, &last, &before_last);
  EXPECT_TRUE(status & PRAY_RAY_DEGENERATE) << status;
  EXPECT_TRUE(status & PRAY_RAY_ENTERED) << status;
  EXPECT_FALSE(status & PRAY_RAY_LOST) << status;
  EXPECT_EQ(steps, 1);
  EXPECT_TRUE(std::isfinite(acc.r) && std::isfinite(acc.t)) << acc.r << " " << acc.t;
}

TEST(TraverseFallback, ARayOutsideItsEntryFaceTakesTheLeastBadCandidate) {
  // Entry face (0, 2, 1) at the origin, the fourth vertex off its far
  // corner, the pixel outside the face: the line from the pixel to the
  // fourth vertex passes the face by, so sigma is constant.
  OneTet m;
  m.sv = {0, 0, 2, 0.0f, 4, 0, 2, 0.5f, 0, 4, 2, 1.0f, 6, 6, 0, 0.25f};
  const float px = 8, py = 2;
  const Stepped s = step(m, px, py);
  ASSERT_EQ(s.degenerate, 1);
  // The fallback's rule, from the same edge values: the candidate exit
  // faces (d,b,c), (a,d,c), (a,b,d) and their smallest weights.
  const km::PrayRay_f& r = s.before;
  const float* q = &m.sv[4 * 3];
  const float dx = q[0] - px, dy = q[1] - py, dz = q[2];
  float sigma[3];
  for (int k = 0; k < 3; ++k)
    sigma[k] = km::pray_edge_value_f(3, dx, dy, dz, r.id[k], r.ux[k], r.uy[k], r.z[k]);
  ASSERT_TRUE(std::all_of(sigma, sigma + 3, [&](float v) {
    return km::pray_is_left_f(v) == km::pray_is_left_f(sigma[0]);
  })) << "the case must have a constant sign triple";
  const float w[3][3] = {{r.lam[0], -sigma[2], sigma[1]},
                         {sigma[2], r.lam[1], -sigma[0]},
                         {-sigma[1], sigma[0], r.lam[2]}};
  float smallest[3];
  for (int k = 0; k < 3; ++k) smallest[k] = std::min({w[k][0], w[k][1], w[k][2]});
  const int slot = smallest[0] >= smallest[1] && smallest[0] >= smallest[2] ? 0
                   : smallest[1] >= smallest[2]                             ? 1
                                                                            : 2;
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(s.after.id[k], k == slot ? 3 : r.id[k]) << "slot " << k;
    EXPECT_EQ(s.after.lam[k], std::max(w[slot][k], 0.0f)) << "weight " << k;
  }
  EXPECT_EQ(s.where, PRAY_STEP_EXITED);
  EXPECT_TRUE(std::isfinite(s.len));
  EXPECT_GE(s.len, 0.0f);
  EXPECT_TRUE(std::isfinite(s.s_to));
}

}  // namespace
}  // namespace pray
