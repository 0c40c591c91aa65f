// Traversal and integration on the host backends: closed forms, watertight
// traversal at degenerate views, golden invariants, cpu against reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "mesh/scenes.h"
#include "optics/transfer_function.h"
#include "render/reference/reference_integrator.h"
#include "render/single_frame.h"
#include "util/kernel_math.h"

namespace pray {
namespace {

std::vector<float> flat_tf(float r, float g, float b, float a) {
  return pack_transfer_table({0, r, g, b, a, 1, r, g, b, a});
}

km::PrayOptics_d optics(const std::vector<float>& tf, int kind, int substeps = 4) {
  km::PrayOptics_d o{};
  o.tf = tf.data();
  o.tf_n = transfer_table_points(tf);
  o.integrator = kind;
  o.substeps = substeps;
  o.tolerance = 1e-3;
  return o;
}

TEST(Integrator, ConstantCoefficientsAreExactForEveryIntegrator) {
  const auto tf = flat_tf(0.2f, 0.5f, 1.0f, 3.0f);
  const double len = 0.4, t_expected = std::exp(-3.0 * 0.4);
  for (int kind : {PRAY_INTEGRATOR_CONSTANT, PRAY_INTEGRATOR_LINEAR, PRAY_INTEGRATOR_EXACT,
                   PRAY_INTEGRATOR_AUTO}) {
    km::PrayAccum_d acc = km::pray_accum_init_d();
    const auto o = optics(tf, kind, 5);
    km::pray_integrate_segment_d(&acc, &o, len, 0.1, 0.9);
    EXPECT_NEAR(acc.t, t_expected, 1e-14);
    EXPECT_NEAR(acc.g, 0.5 * (1 - t_expected), 1e-14);
  }
  std::array<double, 3> rgb{0, 0, 0};
  double t = 1;
  ReferenceIntegrator{tf.data(), 2}.segment(len, 0.1, 0.9, rgb, t);
  EXPECT_NEAR(t, t_expected, 1e-14);
  EXPECT_NEAR(rgb[2], 1.0 * (1 - t_expected), 1e-12);
}

TEST(Integrator, LinearScalarInOneTetMatchesClosedForms) {
  // Extinction linear in s, colour constant: T = exp(-(a0 + a1) L / 2) and
  // C = c (1 - T) exactly, for any a(s).
  const std::vector<float> tf = pack_transfer_table({0, 1, 1, 1, 0.5f, 1, 1, 1, 1, 4.5f});
  const double len = 0.8, s0 = 0.2, s1 = 0.7;
  const double a0 = 0.5 + 4 * s0, a1 = 0.5 + 4 * s1;
  const double t_exact = std::exp(-(a0 + a1) * len / 2);
  std::array<double, 3> rgb{0, 0, 0};
  double t = 1;
  ReferenceIntegrator{tf.data(), 2}.segment(len, s0, s1, rgb, t);
  EXPECT_NEAR(t, t_exact, 1e-13);
  EXPECT_NEAR(rgb[0], 1 - t_exact, 1e-12);
  // The midpoint rule is exact for the optical depth of a linear extinction.
  km::PrayAccum_d acc = km::pray_accum_init_d();
  const auto oc = optics(tf, PRAY_INTEGRATOR_CONSTANT);
  km::pray_integrate_segment_d(&acc, &oc, len, s0, s1);
  EXPECT_NEAR(acc.t, t_exact, 1e-14);
  // The analytic integrator: both closed forms.
  km::PrayAccum_d ex = km::pray_accum_init_d();
  const auto oe = optics(tf, PRAY_INTEGRATOR_EXACT);
  km::pray_integrate_segment_d(&ex, &oe, len, s0, s1);
  EXPECT_NEAR(ex.t, t_exact, 1e-14);
  EXPECT_NEAR(ex.r, 1 - t_exact, 1e-13);

  // Colour linear, extinction constant a: C = c0 - c1 T + (c1 - c0)(1 - T)/(a L).
  const std::vector<float> tf2 = pack_transfer_table({0, 0, 0, 0, 2, 1, 1, 0, 0, 2});
  rgb = {0, 0, 0};
  t = 1;
  ReferenceIntegrator{tf2.data(), 2}.segment(len, 0.0, 1.0, rgb, t);
  const double T = std::exp(-2 * len);
  const double c_exact = 0 - 1 * T + (1 - 0) * (1 - T) / (2 * len);
  EXPECT_NEAR(rgb[0], c_exact, 1e-12);
  // Sub-stepping converges to it (second order).
  double prev_err = 1;
  for (int k : {1, 4, 16}) {
    km::PrayAccum_d a = km::pray_accum_init_d();
    const auto ol = optics(tf2, PRAY_INTEGRATOR_LINEAR, k);
    km::pray_integrate_segment_d(&a, &ol, len, 0.0, 1.0);
    const double err = std::fabs(a.r - c_exact);
    EXPECT_LT(err, prev_err / (k == 1 ? 1 : 10));
    prev_err = err;
  }
  km::PrayAccum_d ex2 = km::pray_accum_init_d();
  const auto oe2 = optics(tf2, PRAY_INTEGRATOR_EXACT);
  km::pray_integrate_segment_d(&ex2, &oe2, len, 0.0, 1.0);
  EXPECT_NEAR(ex2.r, c_exact, 1e-13);
}

TEST(Integrator, ReferenceSplitsAtTransferFunctionKinks) {
  // A spike in extinction between two control points inside the segment:
  // the reference must see it, the midpoint rule cannot.
  const std::vector<float> tf = pack_transfer_table(
      {0, 1, 1, 1, 0, 0.45f, 1, 1, 1, 0, 0.5f, 1, 1, 1, 50, 0.55f, 1, 1, 1, 0, 1, 1, 1, 1, 0});
  std::array<double, 3> rgb{0, 0, 0};
  double t = 1;
  ReferenceIntegrator{tf.data(), 5}.segment(1.0, 0.0, 1.0, rgb, t);
  // Optical depth of the triangle: 50 * width / 2 (width = 0.1 up to float).
  EXPECT_NEAR(t, std::exp(-50.0 * (double(0.55f) - double(0.45f)) / 2), 1e-13);
}

FrameResult render(Backend& backend, const TetMesh& mesh, ViewAngles a, int size, double density,
                   const std::string& tf = "rainbow") {
  FrameSpec spec;
  spec.angles = a;
  spec.width = spec.height = size;
  spec.tiles = 4;
  spec.density = density;
  spec.tf = tf;
  return render_frame(backend, mesh, spec);
}

// Watertight traversal: through the convex cube every ray inside the
// footprint travels exactly the cube's thickness along the view (no lost
// rays, no gaps at vertices/edges/faces it runs through).
TEST(Traversal, CubeRaysAtDegenerateViewsAreWatertight) {
  const TetMesh mesh = build_mesh(make_scene("cube:8"));
  auto cpu = make_cpu_backend(2);
  auto ref = make_reference_backend(2);
  struct View {
    ViewAngles a;
    double thickness;  // along the ray for rays through the front face only
  };
  for (const ViewAngles a : {ViewAngles{0, 0, 0}, ViewAngles{0, 90, 0}, ViewAngles{90, 0, 0},
                             ViewAngles{0, 0, 45}, ViewAngles{0, 45, 0}, ViewAngles{45, 0, 0}}) {
    for (Backend* b : {cpu.get(), ref.get()}) {
      SCOPED_TRACE(b->name() + " at " + std::to_string(a.rx) + "," + std::to_string(a.ry) + "," +
                   std::to_string(a.rz));
      const FrameResult r = render(*b, mesh, a, 128, 0.0);
      EXPECT_EQ(r.counters.lost_rays, 0);
      EXPECT_EQ(r.counters.degenerate_rays, 0);
      EXPECT_GT(r.counters.rays, 1000);
      // Views rotated about the view axis only (rz) or by multiples of 90
      // degrees see the cube face-on: every ray crosses a thickness of 2.
      if ((a.rx == 0 && (a.ry == 0 || a.ry == 90)) || a.rx == 90) {
        for (size_t i = 0; i < r.buffers.path.size(); ++i) {
          if (r.buffers.status[i] & PRAY_RAY_ENTERED) {
            ASSERT_NEAR(r.buffers.path[i], 2.0, 1e-5) << i;
          }
        }
      }
    }
  }
}

TEST(Traversal, ShellRaysLeaveAndReenter) {
  const TetMesh mesh = build_mesh(make_scene("shell:16"));
  auto cpu = make_cpu_backend(2);
  // Looking along x (ry = 90): the central ray crosses the shell twice,
  // r from 1 to 0.5 on each side: path ~ 1 (facets make it slightly less).
  const FrameResult r = render(*cpu, mesh, {0, 90, 0}, 65, 0.0);
  EXPECT_EQ(r.counters.lost_rays, 0);
  const size_t centre = 32 * 65 + 32;
  EXPECT_NEAR(r.buffers.path[centre], 1.0, 0.02);
  // Along z (the hole's axis) the central ray misses the mesh entirely.
  const FrameResult down = render(*cpu, mesh, {0, 0, 0}, 65, 0.0);
  EXPECT_EQ(down.buffers.status[centre] & PRAY_RAY_ENTERED, 0u);
  EXPECT_EQ(down.counters.lost_rays, 0);
}

// The projection tests only the pixels of each row's span (pray_face_row_span):
// every pixel centre the entry test accepts must lie in it, for faces of any
// shape and scale, centres exactly on edges and vertices, faces seen edge-on.
template <class Real>
void row_span_holds_every_entered_pixel() {
  using Km = KernelMath<Real>;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0, 1);
  const PrayTet tet{{0, 1, 2, 3}, {-1, -1, -1, -1}};
  int64_t entered = 0, spanned = 0, boxed = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    // screen positions: random, on the pixel-centre grid (ties), collinear
    // (edge-on), or a sliver; offsets from tiny to huge
    const double scale = std::pow(10.0, -2 + 5 * u(rng)), off = 4000 * u(rng);
    std::vector<Real> sv(16);
    for (int v = 0; v < 4; ++v) {
      double x = off + scale * u(rng), y = off + scale * u(rng);
      if (trial % 4 == 1) x = std::floor(x) + 0.5, y = std::floor(y) + 0.5;  // on centres
      if (trial % 4 == 2 && v == 2) {  // vertex 2 on the line of 0 and 1: edge-on faces
        const double t = u(rng);
        x = double(sv[0]) + t * (double(sv[4]) - double(sv[0]));
        y = double(sv[1]) + t * (double(sv[5]) - double(sv[1]));
      }
      if (trial % 4 == 3 && v == 3) x = double(sv[0]) + 1e-4 * scale, y = double(sv[1]);  // sliver
      sv[4 * size_t(v)] = Real(x), sv[4 * size_t(v) + 1] = Real(y);
      sv[4 * size_t(v) + 2] = Real(u(rng)), sv[4 * size_t(v) + 3] = Real(u(rng));
    }
    for (int f = 0; f < 4; ++f) {
      Real fx[3], fy[3];
      Km::face_screen(&tet, sv.data(), f, fx, fy);
      const double x0 = std::min({double(fx[0]), double(fx[1]), double(fx[2])}) - 2;
      const double x1 = std::max({double(fx[0]), double(fx[1]), double(fx[2])}) + 2;
      const double y0 = std::min({double(fy[0]), double(fy[1]), double(fy[2])}) - 2;
      const double y1 = std::max({double(fy[0]), double(fy[1]), double(fy[2])}) + 2;
      if ((x1 - x0) * (y1 - y0) > 4e4) continue;  // keep the pixel loop small
      for (double py = std::floor(y0) + 0.5; py <= y1; ++py) {
        int c0 = 0, c1 = -1;
        const bool span = Km::row_span(fx, fy, Real(py), &c0, &c1);
        for (double px = std::floor(x0) + 0.5; px <= x1; ++px) {
          typename Km::Ray ray;
          if (!Km::enter(&ray, &tet, sv.data(), f, Real(px), Real(py))) continue;
          ++entered;
          const int col = int(px - 0.5);
          ASSERT_TRUE(span && c0 <= col && col <= c1)
              << "trial " << trial << " face " << f << " pixel (" << px << ", " << py
              << ") entered outside the span [" << c0 << ", " << c1 << "]";
        }
        const int b0 = int(std::floor(x0)), b1 = int(x1 - 0.5);  // the box's columns
        boxed += b1 - b0 + 1;
        if (span) spanned += std::max(0, std::min(b1, c1) - std::max(b0, c0) + 1);
      }
    }
  }
  EXPECT_GT(entered, 100000);                       // the test saw many entered pixels
  EXPECT_LT(double(spanned), 0.6 * double(boxed));  // and the spans leave out most of the box
}

TEST(Projection, RowSpanHoldsEveryEnteredPixelFloat) {
  row_span_holds_every_entered_pixel<float>();
}
TEST(Projection, RowSpanHoldsEveryEnteredPixelDouble) {
  row_span_holds_every_entered_pixel<double>();
}

TEST(Golden, ZeroDensityGivesAnEmptyImage) {
  const TetMesh mesh = build_mesh(make_scene("post:6"));
  auto cpu = make_cpu_backend(2);
  const FrameResult r = render(*cpu, mesh, {10, 20, 0}, 64, 0.0);
  for (float v : r.buffers.image.rgba) ASSERT_EQ(v, 0.0f);
  EXPECT_GT(r.counters.rays, 0);
}

TEST(Golden, SymmetricSceneGivesSymmetricImage) {
  // Cube with a radial field, seen face on: mirror-symmetric up to the
  // (small) asymmetry of the Kuhn split's interpolation.
  RawMesh raw = make_scene("cube:16");
  for (size_t i = 0; i < raw.vertex_count(); ++i) {
    const float x = raw.xyz[3 * i], y = raw.xyz[3 * i + 1], z = raw.xyz[3 * i + 2];
    raw.scalar[i] = std::sqrt(x * x + y * y + z * z);
  }
  const TetMesh mesh = build_mesh(raw);
  auto cpu = make_cpu_backend(2);
  const int n = 129;  // odd: the mirror axis is a pixel column
  const FrameResult r = render(*cpu, mesh, {0, 0, 0}, n, 1.0, "grey");
  // Pixel centres exactly on the silhouette belong to one side only (the
  // consistent tie rule of predicates.h): compare where both rays entered.
  auto entered = [&](int x, int y) {
    return (r.buffers.status[size_t(y) * n + size_t(x)] & PRAY_RAY_ENTERED) != 0;
  };
  double sum = 0, max_diff = 0;
  int compared = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      for (int c = 0; c < 4; ++c) {
        if (!entered(x, y) || !entered(n - 1 - x, y)) continue;
        ++compared;
        const double d = r.buffers.image.pixel(x, y)[c] - r.buffers.image.pixel(n - 1 - x, y)[c];
        sum += d * d;
        max_diff = std::max(max_diff, std::fabs(d));
      }
  ASSERT_GT(compared, n * n);
  EXPECT_LT(std::sqrt(sum / compared), 2e-3);
  EXPECT_LT(max_diff, 2e-2);
}

TEST(Backends, CpuMatchesReferenceOnTheAcceptanceScenes) {
  auto cpu = make_cpu_backend(2);
  auto ref = make_reference_backend(2);
  for (const char* scene : {"cube:32", "shell:32", "post:32"}) {
    const TetMesh mesh = build_mesh(make_scene(scene));
    for (const ViewAngles a : {ViewAngles{0, 0, 0}, ViewAngles{0, 30, 0}, ViewAngles{20, 50, 10}}) {
      const FrameResult c = render(*cpu, mesh, a, 128, 1.0);
      const FrameResult r = render(*ref, mesh, a, 128, 1.0);
      double sum = 0;
      for (size_t i = 0; i < c.buffers.image.rgba.size(); ++i) {
        const double d = double(c.buffers.image.rgba[i]) - r.buffers.image.rgba[i];
        sum += d * d;
      }
      const double rmse = std::sqrt(sum / double(c.buffers.image.rgba.size()));
      EXPECT_LT(rmse, 1e-3) << scene;
      EXPECT_EQ(c.counters.lost_rays, 0) << scene;
      EXPECT_EQ(r.counters.lost_rays, 0) << scene;
      // Same traversal in another precision: where a ray runs exactly
      // through vertices the two may walk different (zero-length) tets of
      // the vertex star, but the distance travelled inside is the same.
      for (size_t i = 0; i < c.buffers.path.size(); ++i) {
        if (!(c.buffers.status[i] & PRAY_RAY_TERMINATED)) {
          ASSERT_NEAR(c.buffers.path[i], r.buffers.path[i], 1e-4) << scene << " pixel " << i;
        }
      }
    }
  }
}

TEST(Backends, ImageDoesNotDependOnTilingOrDevices) {
  const TetMesh mesh = build_mesh(make_scene("shell:12"));
  FrameSpec spec;
  spec.angles = {15, 35, 0};
  spec.width = spec.height = 80;
  auto one = make_cpu_backend(1);
  auto three = make_cpu_backend(3);
  spec.tiles = 1;
  const FrameResult a = render_frame(*one, mesh, spec);
  spec.tiles = 7;
  const FrameResult b = render_frame(*three, mesh, spec);
  spec.projection = ProjectionScheme::All;
  const FrameResult c = render_frame(*three, mesh, spec);
  EXPECT_EQ(a.buffers.image.rgba, b.buffers.image.rgba);
  EXPECT_EQ(a.buffers.steps, b.buffers.steps);
  EXPECT_EQ(a.buffers.image.rgba, c.buffers.image.rgba);
}

}  // namespace
}  // namespace pray
