// Rotation (eq. 3.1-3.4), fitting, transfer functions and their lookup.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mesh/scenes.h"
#include "optics/transfer_function.h"
#include "test_support.h"
#include "util/kernel_math.h"
#include "view/camera.h"

namespace pray {
namespace {

glm::dvec3 rotate(const ViewAngles& a, glm::dvec3 p) {
  return p * rotation_matrix(a);
}

TEST(View, RotationFollowsEquation34) {
  const glm::dvec3 x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
  auto near = [](glm::dvec3 a, glm::dvec3 b) { return glm::length(a - b) < 1e-12; };
  EXPECT_TRUE(near(rotate({0, 0, 0}, x), x));
  // Row vector times Ry(90): x' = x cos - z sin, z' = x sin + z cos.
  EXPECT_TRUE(near(rotate({0, 90, 0}, x), z));
  EXPECT_TRUE(near(rotate({0, 90, 0}, z), -x));
  // Rx(90): y' = y cos + z sin, z' = -y sin + z cos.
  EXPECT_TRUE(near(rotate({90, 0, 0}, y), -z));
  // Rz(90): x' = x cos + y sin, y' = -x sin + y cos.
  EXPECT_TRUE(near(rotate({0, 0, 90}, x), -y));
  // Order: P . Rx . Ry . Rz.
  const glm::dvec3 p{0.3, -0.7, 0.2};
  const glm::dvec3 step = rotate({0, 0, 40}, rotate({0, 25, 0}, rotate({10, 0, 0}, p)));
  EXPECT_TRUE(near(rotate({10, 25, 40}, p), step));
}

TEST(View, QuarterTurnsAreExact) {
  // cos(90 deg) must be 0, not 6e-17: an axis-aligned view must not tilt the
  // mesh (found by the stability suite: rays in the plane of edge-on faces).
  for (const ViewAngles a : {ViewAngles{90, 0, 0}, ViewAngles{0, 90, 0}, ViewAngles{0, 0, 90},
                             ViewAngles{-90, 180, 270}, ViewAngles{450, 0, 0}}) {
    const glm::dmat3 m = rotation_matrix(a);
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) {
        const double v = m[c][r];
        EXPECT_TRUE(v == 0 || v == 1 || v == -1) << a.rx << "," << a.ry << "," << a.rz;
      }
  }
}

TEST(View, FitKeepsTheBoundingSphereInsideAndSnapsScale) {
  const TetMesh mesh = build_mesh(make_scene("cube:4"));
  for (double ry : {0.0, 30.0, 45.0}) {
    const Camera c = fit_camera(mesh, {0, ry, 0}, 300, 200);
    const glm::dvec3 centre = c.to_screen({0, 0, 0});
    EXPECT_DOUBLE_EQ(centre.x, 150.5);
    EXPECT_DOUBLE_EQ(centre.y, 100.5);
    EXPECT_LE(c.scale * mesh.radius, 100.0);
    EXPECT_GT(c.scale * mesh.radius, 100.0 * 0.97 * 0.875);
    int e = 0;
    const double m = std::frexp(c.scale, &e);
    EXPECT_EQ(std::fmod(m * 16, 1.0), 0.0) << c.scale;  // 4 significant bits
    for (const auto& v : mesh.vertices) {
      const glm::dvec3 s = c.to_screen({v.x, v.y, v.z});
      EXPECT_GE(s.x, 0);
      EXPECT_LE(s.x, 300);
      EXPECT_GE(s.y, 0);
      EXPECT_LE(s.y, 200);
    }
  }
}

TEST(View, CubeVerticesLandOnPixelCentresAtAxisAlignedViews) {
  const TetMesh mesh = build_mesh(make_scene("cube:32"));
  const Camera c = fit_camera(mesh, {0, 0, 0}, 512, 512);
  for (const auto& v : mesh.vertices) {
    const glm::dvec3 s = c.to_screen({v.x, v.y, v.z});
    EXPECT_EQ(s.x - std::floor(s.x), 0.5);
    EXPECT_EQ(s.y - std::floor(s.y), 0.5);
  }
}

TEST(TransferFunction, PresetsAndDensity) {
  for (const auto& name : transfer_function_presets()) {
    const TransferFunction tf = load_transfer_function(name);
    ASSERT_GE(tf.size(), 2) << name;
    for (size_t i = 1; i < tf.points.size(); ++i) EXPECT_GT(tf.points[i].s, tf.points[i - 1].s);
  }
  const TransferFunction grey = load_transfer_function("grey");
  const auto packed = grey.packed(2.5);
  ASSERT_EQ(packed.size(), 10u + PRAY_TF_RECORD * 3u);  // 2 points, 3 piece records
  EXPECT_EQ(transfer_table_points(packed), 2);
  EXPECT_FLOAT_EQ(packed[9], float(grey.points[1].a * 2.5));
}

TEST(TransferFunction, FileFormatAndErrors) {
  const std::string dir = test::temp_dir("tf");
  const std::string good = test::write_file(
      dir + "/good.tf", "# s r g b a\n0 0 0 0 0\n\n0.5 1 0 0 2 # red\n1 1 1 1 4\n");
  const TransferFunction tf = load_transfer_function(good);
  ASSERT_EQ(tf.size(), 3);
  EXPECT_DOUBLE_EQ(tf.points[1].a, 2.0);
  const std::pair<const char*, const char*> bad[] = {
      {"0 0 0 0\n", "expected 5 numbers"},
      {"0 0 0 0 x\n", "not a number"},
      {"0.5 0 0 0 1\n0.5 1 1 1 1\n", "increase"},
      {"1.5 0 0 0 1\n", "[0, 1]"},
      {"0 0 0 0 -1\n", ">= 0"},
      {"0 2 0 0 1\n", "colour"},
      {"# nothing\n", "no control points"},
  };
  for (const auto& [text, phrase] : bad) {
    const std::string path = test::write_file(dir + "/bad.tf", text);
    try {
      load_transfer_function(path);
      ADD_FAILURE() << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(phrase), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
  EXPECT_THROW(load_transfer_function(dir + "/missing.tf"), InputError);
}

// The piece records (tf.h) against the plain definition, for every hint a
// caller can pass: value p_k + w (p_{k+1} - p_k), w = (s - s_k) / (s_{k+1} - s_k),
// the end values outside, the piece a binary search finds.
TEST(TransferFunction, PieceRecordsMatchTheDefinitionForEveryHint) {
  const TransferFunction fire = load_transfer_function("fire");
  const auto table = fire.packed(1.7);
  const int n = fire.size();
  ASSERT_EQ(transfer_table_points(table), n);
  for (const float v : table) ASSERT_TRUE(std::isfinite(v));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.1, 1.1);
  std::vector<double> probes;
  for (int i = 0; i < 2000; ++i) probes.push_back(u(rng));
  for (const auto& p : fire.points) probes.push_back(float(p.s));  // at control points
  for (const double s : probes) {
    int k = -1;
    while (k + 1 < n && double(table[5 * size_t(k + 1)]) <= s) ++k;
    double want[4];
    for (int c = 0; c < 4; ++c) {
      const auto at = [&](int j) { return double(table[5 * size_t(j) + 1 + size_t(c)]); };
      if (k < 0 || k == n - 1) {
        want[c] = at(k < 0 ? 0 : n - 1);
      } else {
        const double s0 = table[5 * size_t(k)], s1 = table[5 * size_t(k) + 5];
        want[c] = at(k) + (s - s0) / (s1 - s0) * (at(k + 1) - at(k));
      }
    }
    for (int hint = -3; hint <= n + 1; ++hint) {
      int piece = hint;
      const auto got = km::pray_tf_eval_piece_d(table.data(), n, s, &piece);
      ASSERT_EQ(piece, k) << "s = " << s << " hint " << hint;
      const double g[4] = {got.r, got.g, got.b, got.a};
      for (int c = 0; c < 4; ++c) ASSERT_NEAR(g[c], want[c], 1e-12 * (1 + std::fabs(want[c])));
    }
  }
}

// Two control points that round to one float s: an empty piece, never
// chosen, and every entry of the table stays finite (no 0/0 slope).
TEST(TransferFunction, ControlPointsMergedByRoundingLeaveAnEmptyPiece) {
  const std::vector<float> table =
      pack_transfer_table({0, 0, 0, 0, 1, 0.5f, 1, 0, 0, 2, 0.5f, 0, 1, 0, 3, 1, 1, 1, 1, 4});
  for (const float v : table) ASSERT_TRUE(std::isfinite(v));
  int piece = -1;
  const auto at = km::pray_tf_eval_piece_d(table.data(), 4, 0.5, &piece);
  EXPECT_EQ(piece, 2);  // the later of the two: s_2 <= 0.5 < s_3
  EXPECT_EQ(at.g, 1.0);
  EXPECT_EQ(at.a, 3.0);
}

TEST(TransferFunction, SharedLookupInterpolatesAndClamps) {
  const std::vector<float> tf = pack_transfer_table({0.2f, 0, 0, 0, 1, 0.6f, 1, 0.5f, 0, 3});
  auto at = [&](double s) { return km::pray_tf_eval_d(tf.data(), 2, s); };
  EXPECT_DOUBLE_EQ(at(0.0).a, 1.0);
  EXPECT_DOUBLE_EQ(at(0.9).a, 3.0);
  EXPECT_NEAR(at(0.4).a, 2.0, 1e-7);
  EXPECT_NEAR(at(0.4).g, 0.25, 1e-7);
  const auto f = km::pray_tf_eval_f(tf.data(), 2, 0.5f);
  EXPECT_NEAR(f.r, 0.75f, 1e-6f);
}

}  // namespace
}  // namespace pray
