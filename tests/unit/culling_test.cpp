// Culling what the transfer function hides (optics/visibility, mesh/submesh,
// render/frame_context): the interval test is exact for the piecewise-linear
// function and conservative, the sub-mesh is a mesh whose dropped region is
// a hole, and walking it gives the picture of the whole mesh, up to rounding,
// with fewer steps: thresholds, a thin visible shell, isolated islands, a
// culled region that touches a hole, axis-aligned views.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>
#include <string>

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

// s, a pairs as the control points of a table, all that tf_visible and
// VisibleRanges read; s may repeat (two control points that round to one
// float s).
std::vector<float> points_of(const std::vector<std::pair<float, float>>& points) {
  std::vector<float> p;
  for (const auto& [s, a] : points) p.insert(p.end(), {s, 1, 1, 1, a});
  return p;
}

// A byte a tet as submesh's mask.
TetBits bits_of(const std::vector<uint8_t>& keep) {
  TetBits bits((keep.size() + 63) / 64, 0);
  for (size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) bits[i / 64] |= uint64_t(1) << (i % 64);
  return bits;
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

// The merged ranges answer as tf_visible does, interval for interval:
// random tables, all zero, all non-zero or mixed, with repeated s and with
// pieces that share their ends; intervals whose ends are the breakpoints,
// a float step or the margin off them, anywhere, infinite, of zero width.
// meets_every is sound: when it holds, so does tf_visible for every
// interval it speaks for.
TEST(Visibility, TheMergedRangesAreTheIntervalTest) {
  const double inf = std::numeric_limits<double>::infinity();
  std::mt19937 rng(27);
  std::uniform_real_distribution<double> anywhere(-0.3, 1.3);
  int64_t seen = 0, hidden = 0, everywhere = 0;
  for (int round = 0; round < 3000; ++round) {
    const int n = int(rng() % 7);
    std::vector<std::pair<float, float>> points;
    float s = float(int(rng() % 5) - 1) * 0.1f;
    for (int k = 0; k < n; ++k) {
      s += float(rng() % 3) * 0.1f;  // steps of 0, 0.1 or 0.2: repeats
      const float a = round % 3 == 0   ? 0.0f
                      : round % 3 == 1 ? float(1 + rng() % 3)
                      : rng() % 2      ? 0.0f
                                       : 2.5f;
      points.push_back({s, a});
    }
    const std::vector<float> tf = points_of(points);
    const VisibleRanges ranges(tf, n);
    std::vector<double> ends = {-inf, inf, -1, 2};
    for (const auto& p : points)
      for (const double e : {double(p.first), double(std::nextafter(p.first, -2.0f)),
                             double(std::nextafter(p.first, 2.0f)), p.first - 1e-6, p.first + 1e-6})
        ends.push_back(e);
    for (int k = 0; k < 4; ++k) ends.push_back(anywhere(rng));
    for (const double lo : ends)
      for (const double hi : ends) {
        if (lo > hi) continue;
        const bool want = tf_visible(tf, n, lo, hi);
        ASSERT_EQ(ranges.meets(lo, hi), want)
            << "round " << round << " [" << lo << ", " << hi << "]";
        ++(want ? seen : hidden);
      }
    if (round % 20 != 0) continue;
    for (const double low : ends)
      for (const double high : ends) {
        if (!ranges.meets_every(low, high)) continue;
        ++everywhere;
        for (const double lo : ends)
          for (const double hi : ends) {
            if (lo > hi || hi < low || lo > high) continue;
            ASSERT_TRUE(tf_visible(tf, n, lo, hi)) << "round " << round << " every [" << low << ", "
                                                   << high << "]: [" << lo << ", " << hi << "]";
          }
      }
  }
  EXPECT_GT(seen, 100000);
  EXPECT_GT(hidden, 100000);
  EXPECT_GT(everywhere, 1000);
  // NaN ends meet nothing, as in tf_visible; a table whose s decreases is refused.
  const auto all = points_of({{0.0f, 1}, {1.0f, 1}});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(VisibleRanges(all, 2).meets(nan, nan));
  EXPECT_FALSE(tf_visible(all, 2, nan, nan));
  EXPECT_THROW(VisibleRanges(points_of({{0.5f, 1}, {0.4f, 1}}), 2), std::invalid_argument);
  // the ranges as merged: a threshold is one, a band between two zeros one, two bands two
  EXPECT_EQ(VisibleRanges(points_of({{0.0f, 0}, {0.6f, 0}, {0.7f, 4}}), 3).size(), 1u);
  EXPECT_EQ(VisibleRanges(points_of({{0.4f, 0}, {0.5f, 3}, {0.6f, 0}}), 3).size(), 1u);
  EXPECT_EQ(VisibleRanges(points_of({{0.1f, 1}, {0.2f, 0}, {0.3f, 0}, {0.4f, 1}}), 4).size(), 2u);
  EXPECT_EQ(VisibleRanges(points_of({{0.0f, 0}, {1.0f, 0}}), 2).size(), 0u);
}

// Each tet's bit is tf_visible of its widened interval, tet by tet: point
// data, values past [0, 1] (as --range makes them) and cell data; one
// thread and chunks of words on threads, the last word partly past the
// tets; tables that hide nothing (the pass over the vertices answers), some
// tets or every tet.
TEST(Visibility, TheTetBitsAreTheIntervalTestOfEachTet) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> value(-0.1f, 1.1f);
  std::vector<std::vector<std::pair<float, float>>> tables = {
      {{0, 0}, {0.2f, 0.6f}, {1, 4}},            // zero at 0 only: hides nothing in [0, 1]
      {{0, 1}, {1, 1}},                          // visible everywhere
      {{0, 0}, {0.6f, 0}, {0.601f, 2}, {1, 4}},  // threshold 0.6
      {{0.45f, 0}, {0.5f, 3}, {0.55f, 0}},       // a band
      {{0, 0}, {1, 0}},                          // nothing visible
      {{0, 2}, {0.3f, 0}, {0.7f, 0}, {1, 1}},    // both ends
  };
  for (int k = 0; k < 4; ++k) {  // random ones
    std::vector<std::pair<float, float>> t;
    float s = 0;
    for (int p = 0; p < 5; ++p)
      t.push_back({s += float(1 + rng() % 4) * 0.05f, rng() % 2 ? 0.0f : 1.0f});
    tables.push_back(t);
  }
  int every_tet = 0, some_hidden = 0;  // cases of each kind
  for (const char* scene : {"cube:5", "cube:37"}) {
    SCOPED_TRACE(scene);
    TetMesh mesh = build_mesh(make_scene(scene));
    const size_t n = mesh.tets.size();
    ASSERT_NE(n % 64, 0u);
    for (const std::string data : {"points", "past [0, 1]", "cells"}) {
      SCOPED_TRACE(data);
      if (data == "past [0, 1]")
        for (Vertex& v : mesh.vertices) v.s = v.s * 1.4f - 0.2f;
      if (data == "cells") {
        mesh.tet_scalar.resize(n);
        for (float& v : mesh.tet_scalar) v = value(rng);
      }
      for (const auto& points : tables)
        for (const double margin : {visibility_margin(0), visibility_margin(16)}) {
          const std::vector<float> tf = table(points);
          const int np = int(points.size());
          const TetBits bits = visible_tets(mesh, tf, np, margin);
          ASSERT_EQ(bits.size(), (n + 63) / 64);
          EXPECT_EQ(bits.back() >> (n % 64), 0u) << "bits past the last tet";
          size_t count = 0;
          for (size_t i = 0; i < n; ++i) {
            float lo = mesh.vertices[size_t(mesh.tets[i].v[0])].s, hi = lo;
            for (int k = 1; k < 4; ++k) {
              lo = std::min(lo, mesh.vertices[size_t(mesh.tets[i].v[k])].s);
              hi = std::max(hi, mesh.vertices[size_t(mesh.tets[i].v[k])].s);
            }
            if (!mesh.tet_scalar.empty()) lo = hi = mesh.tet_scalar[i];
            const bool want = tf_visible(tf, np, double(lo) - margin, double(hi) + margin);
            ASSERT_EQ((bits[i / 64] >> (i % 64)) & 1, uint64_t(want)) << "tet " << i;
            count += want;
          }
          EXPECT_EQ(kept_tets(bits), count);
          ++(count == n ? every_tet : some_hidden);
        }
    }
  }
  EXPECT_GT(every_tet, 4);
  EXPECT_GT(some_hidden, 4);
}

TEST(Submesh, KeepingEveryTetGivesTheMeshAndADroppedRegionIsAHole) {
  const TetMesh mesh = build_mesh(make_scene("shell:8"));
  const TetMesh same = submesh(mesh, bits_of(std::vector<uint8_t>(mesh.tets.size(), 1)));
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
  const TetMesh part = submesh(mesh, bits_of(keep));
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

  // the mask: a bit a tet, none past the last
  const TetMesh odd = build_mesh(make_scene("cube:5"));  // 750 tets: 12 words, 46 bits in the last
  TetBits all = bits_of(std::vector<uint8_t>(odd.tets.size(), 1));
  EXPECT_EQ(kept_tets(all), odd.tets.size());
  EXPECT_EQ(submesh(odd, all).tets.size(), odd.tets.size());
  all.back() |= uint64_t(1) << 63;
  EXPECT_THROW(submesh(odd, all), std::logic_error);
  all.pop_back();
  EXPECT_THROW(submesh(odd, all), std::logic_error);
}

struct CullCase {
  std::string scene;
  std::vector<std::pair<float, float>> tf;  // s, extinction (white)
  ViewAngles view;
  const char* what;
};

// Large meshes are cut on threads (chunks of mask words, kept tets numbered
// by their rank among the kept): the result is the serial definition, tet
// for tet and face for face, whatever is kept.
TEST(Submesh, ChunkedOnThreadsItIsTheSerialDefinition) {
  const TetMesh mesh = build_mesh(make_scene("cube:37"));  // 303,918 tets: cut in chunks
  ASSERT_GT(mesh.tets.size(), 200000u);
  ASSERT_NE(mesh.tets.size() % 64, 0u);  // the last word partly past the tets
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
    const TetMesh sub = submesh(mesh, bits_of(keep));
    ASSERT_EQ(sub.tets.size(), tets.size()) << p;
    for (size_t i = 0; i < tets.size(); ++i)
      for (int k = 0; k < 4; ++k) {
        ASSERT_EQ(sub.tets[i].v[k], tets[i].v[k]) << p << " tet " << i;
        ASSERT_EQ(sub.tets[i].n[k], tets[i].n[k]) << p << " tet " << i;
      }
    EXPECT_EQ(sub.external_faces, faces) << p;
  }
}

// A transfer function that hides nothing, or almost nothing, makes no
// sub-mesh: the renderers walk the mesh itself (a copy of a 5 M-tet mesh
// took most of a frame; a few holes cost more than they save).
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
  // Ten tets' vertices at 0, all others at 1, clear below 0.5: a few tets
  // hidden (under 5%), not worth a sub-mesh's holes.
  TetMesh few = build_mesh(make_scene("cube:12"));
  for (auto& v : few.vertices) v.s = 1;
  for (size_t t = 0; t < 10; ++t)
    for (const int32_t v : few.tets[t].v) few.vertices[size_t(v)].s = 0;
  const FrameContext clear_below =
      make_frame_context(few,
                         load_transfer_function(test::write_file(dir + "/below.tf",
                                                                 "0 1 0 0 0\n0.5 1 0 0 0\n"
                                                                 "0.51 0 0 1 1\n1 0 0 1 1\n")),
                         settings);
  const TetBits keep =
      visible_tets(few, clear_below.tf, clear_below.tf_points, visibility_margin(0));
  EXPECT_LE(kept_tets(keep), few.tets.size() - 10) << "some are hidden";
  EXPECT_GT(kept_tets(keep), few.tets.size() * 95 / 100) << "few are hidden";
  EXPECT_FALSE(visible_submesh(few, clear_below).has_value());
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
