// Culling what the transfer function hides (optics/visibility, mesh/submesh,
// render/frame_context): the interval test is exact for the piecewise-linear
// function and conservative, the sub-mesh is a mesh whose dropped region is
// a hole, and walking it gives the picture of the whole mesh, up to rounding,
// with fewer steps: thresholds, a thin visible shell, isolated islands, a
// culled region that touches a hole, axis-aligned views.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>

#include "mesh/scenes.h"
#include "mesh/submesh.h"
#include "optics/visibility.h"
#include "render/single_frame.h"
#include "stability_cases.h"
#include "test_support.h"

namespace pray {
namespace {

// s, a pairs as a packed table (colour white).
std::vector<float> table(const std::vector<std::pair<float, float>>& points) {
  std::vector<float> p;
  for (const auto& [s, a] : points) p.insert(p.end(), {s, 1, 1, 1, a});
  return pack_transfer_table(p);
}

TEST(Visibility, TheIntervalTestIsExactAndConservative) {
  // zero below 0.6, rising to 0.7, constant after 0.9
  const auto tf = table({{0.0f, 0}, {0.6f, 0}, {0.7f, 4}, {0.9f, 8}});
  const int n = 4;
  EXPECT_FALSE(tf_visible(tf, n, 0.0, 0.59));
  EXPECT_FALSE(tf_visible(tf, n, 0.1, 0.2));
  EXPECT_TRUE(tf_visible(tf, n, 0.59, 0.61));
  EXPECT_TRUE(tf_visible(tf, n, 0.65, 0.66));
  EXPECT_TRUE(tf_visible(tf, n, 0.95, 1.0));   // past the last point: its value
  EXPECT_TRUE(tf_visible(tf, n, 0.6f, 0.6f));  // the zero end of a rising piece: kept
  EXPECT_TRUE(tf_visible(tf, n, -1, 2));
  // a band: visible only on (0.45, 0.55)
  const auto band = table({{0.45f, 0}, {0.5f, 3}, {0.55f, 0}});
  EXPECT_FALSE(tf_visible(band, 3, 0.0, 0.44));
  EXPECT_FALSE(tf_visible(band, 3, 0.56, 1.0));
  EXPECT_TRUE(tf_visible(band, 3, 0.3, 0.46));
  EXPECT_TRUE(tf_visible(band, 3, 0.0, 1.0));  // spans the band without a vertex in it
  // opaque below the first point
  EXPECT_TRUE(tf_visible(table({{0.5f, 2}, {0.6f, 0}}), 2, 0.0, 0.1));
  // nothing visible anywhere (or --density 0)
  EXPECT_FALSE(tf_visible(table({{0.0f, 0}, {1.0f, 0}}), 2, 0.0, 1.0));
  TransferFunction rainbow = load_transfer_function("rainbow");
  EXPECT_FALSE(tf_visible(rainbow.packed(0.0), rainbow.size(), 0.0, 1.0));
}

TEST(Submesh, KeepingEveryTetGivesTheMeshAndADroppedRegionIsAHole) {
  const TetMesh mesh = build_mesh(make_scene("shell:8"));
  const TetMesh same = submesh(mesh, std::vector<uint8_t>(mesh.tets.size(), 1));
  EXPECT_NE(same.id, mesh.id);
  ASSERT_EQ(same.tets.size(), mesh.tets.size());
  for (size_t i = 0; i < mesh.tets.size(); ++i)
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(same.tets[i].v[k], mesh.tets[i].v[k]);
      EXPECT_EQ(same.tets[i].n[k], mesh.tets[i].n[k]);
    }
  EXPECT_EQ(same.external_faces, mesh.external_faces);

  std::mt19937 rng(5);
  std::vector<uint8_t> keep(mesh.tets.size());
  for (auto& k : keep) k = uint8_t(rng() % 3 != 0);
  const TetMesh part = submesh(mesh, keep);
  size_t kept = 0, faces = 0;
  for (const uint8_t k : keep) kept += k;
  ASSERT_EQ(part.tets.size(), kept);
  EXPECT_EQ(part.vertices.size(), mesh.vertices.size());
  EXPECT_EQ(part.bounds.lo, mesh.bounds.lo);
  EXPECT_EQ(part.radius, mesh.radius);
  for (size_t i = 0; i < part.tets.size(); ++i)
    for (int f = 0; f < 4; ++f) {
      const int32_t n = part.tets[i].n[f];
      if (n < 0) {
        ++faces;
        continue;
      }
      ASSERT_LT(size_t(n >> 2), part.tets.size());
      EXPECT_EQ(part.tets[size_t(n >> 2)].n[n & 3], int32_t(i << 2) | f);  // links point back
    }
  EXPECT_EQ(part.external_faces.size(), faces);
  for (const int32_t code : part.external_faces)
    EXPECT_LT(part.tets[size_t(code >> 2)].n[code & 3], 0);
}

struct CullCase {
  std::string scene;
  std::vector<std::pair<float, float>> tf;  // s, extinction (white)
  ViewAngles view;
  const char* what;
};

// Large meshes are cut on threads (chunks of tets, kept tets numbered by
// their rank among the kept): the result is the serial definition, tet for
// tet and face for face, whatever is kept.
TEST(Submesh, ChunkedOnThreadsItIsTheSerialDefinition) {
  const TetMesh mesh = build_mesh(make_scene("cube:36"));  // 279,936 tets: cut in chunks
  ASSERT_GT(mesh.tets.size(), 200000u);
  std::mt19937 rng(5);
  for (const double p : {0.0, 0.03, 0.5, 1.0}) {
    std::vector<uint8_t> keep(mesh.tets.size());
    std::bernoulli_distribution coin(p);
    for (auto& k : keep) k = coin(rng) ? 1 : 0;
    std::vector<int32_t> index(keep.size(), -1);
    int32_t kept = 0;
    for (size_t i = 0; i < keep.size(); ++i)
      if (keep[i]) index[i] = kept++;
    std::vector<PrayTet> tets;
    std::vector<int32_t> faces;
    for (size_t i = 0; i < keep.size(); ++i) {
      if (!keep[i]) continue;
      PrayTet t = mesh.tets[i];
      for (int f = 0; f < 4; ++f) {
        const int32_t nb = t.n[f];
        t.n[f] =
            nb >= 0 && index[size_t(nb >> 2)] >= 0 ? (index[size_t(nb >> 2)] << 2) | (nb & 3) : -1;
        if (t.n[f] < 0) faces.push_back((int32_t(tets.size()) << 2) | f);
      }
      tets.push_back(t);
    }
    const TetMesh sub = submesh(mesh, keep);
    ASSERT_EQ(sub.tets.size(), tets.size()) << p;
    for (size_t i = 0; i < tets.size(); ++i)
      for (int k = 0; k < 4; ++k) {
        ASSERT_EQ(sub.tets[i].v[k], tets[i].v[k]) << p << " tet " << i;
        ASSERT_EQ(sub.tets[i].n[k], tets[i].n[k]) << p << " tet " << i;
      }
    EXPECT_EQ(sub.external_faces, faces) << p;
  }
}

// A transfer function that hides nothing makes no sub-mesh: the renderers
// walk the mesh itself (a copy of a 5 M-tet mesh took most of a frame).
TEST(Culling, NothingHiddenMeansNoCopy) {
  const TetMesh mesh = build_mesh(make_scene("cube:6"));
  const std::string dir = test::temp_dir("cull-none");
  FrameSettings settings;
  const FrameContext all = make_frame_context(
      mesh, load_transfer_function(test::write_file(dir + "/all.tf", "0 1 0 0 1\n1 0 0 1 1\n")),
      settings);
  EXPECT_FALSE(visible_submesh(mesh, all).has_value());
  const FrameContext half = make_frame_context(
      mesh,
      load_transfer_function(
          test::write_file(dir + "/half.tf", "0 1 0 0 0\n0.5 1 0 0 0\n0.51 0 0 1 1\n1 0 0 1 1\n")),
      settings);
  const std::optional<TetMesh> visible = visible_submesh(mesh, half);
  ASSERT_TRUE(visible.has_value());
  EXPECT_LT(visible->tets.size(), mesh.tets.size());
}

TEST(Culling, WalkingTheVisibleSubmeshGivesTheSamePicture) {
  const std::string dir = test::temp_dir("culling");
  const std::vector<CullCase> cases = {
      {"cube:16", {{0, 0}, {0.6f, 0}, {0.7f, 4}, {1, 8}}, {20, 30, 0}, "threshold 0.6: islands"},
      {"cube:16", {{0, 0}, {0.6f, 0}, {0.7f, 4}, {1, 8}}, {0, 0, 0}, "islands, axis-aligned"},
      {"shell:16", {{0.45f, 0}, {0.5f, 6}, {0.55f, 0}}, {20, 40, 0}, "a thin visible shell"},
      {"post:16", {{0, 0}, {0.5f, 0}, {1, 5}}, {90, 0, 0}, "a culled region touching the hole"},
      {"demo", {{0, 0}, {0.4f, 0}, {0.6f, 3}, {1, 1}}, {70, 0, 0}, "the demo's shell"},
      {"shell:16", {{0, 0}, {1, 0}}, {20, 40, 0}, "nothing visible"},
  };
  auto cpu = make_cpu_backend(2);
  auto ref = make_reference_backend(2);
  for (size_t i = 0; i < cases.size(); ++i) {
    const CullCase& c = cases[i];
    SCOPED_TRACE(c.scene + ": " + c.what);
    std::string text;
    for (const auto& [s, a] : c.tf)
      text += std::to_string(s) + " 1 0.8 0.5 " + std::to_string(a) + "\n";
    const TetMesh mesh = build_mesh(make_scene(c.scene));
    FrameSpec spec;
    spec.tf = test::write_file(dir + "/tf" + std::to_string(i) + ".txt", text);
    spec.angles = c.view;
    spec.width = spec.height = 96;
    spec.tiles = 4;
    spec.density = 0.5;
    FrameContext ctx = make_frame_context(mesh, load_transfer_function(spec.tf), spec);
    const std::optional<TetMesh> visible = visible_submesh(mesh, ctx);
    const TetMesh& walked = visible ? *visible : mesh;
    EXPECT_LE(walked.tets.size(), mesh.tets.size());
    for (Backend* b : {cpu.get(), ref.get()}) {
      FrameSpec s = spec;
      if (b == ref.get()) {
        s.precision = Precision::Double;
        s.integrator.kind = PRAY_INTEGRATOR_EXACT;
      }
      const FrameResult whole = render_frame(*b, mesh, s);
      const FrameResult culled = render_frame(*b, walked, s);
      EXPECT_EQ(culled.counters.lost_rays, 0) << b->name();
      EXPECT_LE(culled.counters.steps, whole.counters.steps) << b->name();
      const auto e = stability::image_error(culled.buffers.image, whole.buffers.image);
      EXPECT_LE(e.rmse, 1e-5) << b->name();
      EXPECT_LE(e.max_abs, 1e-4) << b->name();
    }
  }
}

}  // namespace
}  // namespace pray

namespace pray {
namespace {

TEST(CullingCli, StatsAndInfoReportTheWalkedSubmesh) {
  const std::string dir = test::temp_dir("culling-cli");
  const std::string tf = test::write_file(dir + "/thr.txt", "0 0 0 0 0\n0.6 0 0 1 0\n1 1 0 0 8\n");
  const std::string args = "render --scene cube:12 --size 48 --backend cpu --quiet --tf " + tf;
  const auto on = test::run_pray(args + " --stats " + dir + "/on.json --out " + dir + "/on.exr");
  ASSERT_EQ(on.exit_code, 0) << on.err;
  const auto off =
      test::run_pray(args + " --cull off --stats " + dir + "/off.json --out " + dir + "/off.exr");
  ASSERT_EQ(off.exit_code, 0) << off.err;
  const auto a = nlohmann::json::parse(test::read_file(dir + "/on.json"));
  const auto b = nlohmann::json::parse(test::read_file(dir + "/off.json"));
  EXPECT_EQ(a["config"]["cull"], "on");
  EXPECT_EQ(b["config"]["cull"], "off");
  EXPECT_TRUE(a["mesh"]["culling"]["enabled"].get<bool>());
  EXPECT_FALSE(b["mesh"]["culling"]["enabled"].get<bool>());
  const int64_t visible = a["mesh"]["culling"]["visible_tets"];
  EXPECT_GT(visible, 0);
  EXPECT_LT(visible, a["mesh"]["tets"].get<int64_t>());
  EXPECT_LT(a["frames"][0]["steps"].get<int64_t>(), b["frames"][0]["steps"].get<int64_t>());
  EXPECT_EQ(a["frames"][0]["lost_rays"], 0);
  const auto info = test::run_pray("info scene:cube:12 --tf " + tf);
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const auto i = nlohmann::json::parse(info.out);
  EXPECT_EQ(i["culling"]["visible_tets"], visible);
  EXPECT_EQ(i["culling"]["boundary_faces"], a["mesh"]["culling"]["boundary_faces"]);
  const auto bad = test::run_pray(args + " --cull maybe");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--cull: 'maybe' is not on or off"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace pray
