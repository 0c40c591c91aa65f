// Mesh model: validation, orientation, adjacency, boundary faces, hex split.
#include "mesh/mesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "mesh/scenes.h"
#include "test_support.h"

namespace pray {
namespace {

RawMesh single_tet() {
  RawMesh m;
  m.source = "test";
  m.add_vertex(0, 0, 0, 0);
  m.add_vertex(1, 0, 0, 1);
  m.add_vertex(0, 1, 0, 2);
  m.add_vertex(0, 0, 1, 3);
  m.tets = {0, 1, 2, 3};
  return m;
}

// Every interior face is matched both ways with the same three vertices.
void expect_consistent_adjacency(const TetMesh& mesh) {
  size_t boundary = 0;
  for (size_t t = 0; t < mesh.tets.size(); ++t)
    for (int f = 0; f < 4; ++f) {
      const int32_t n = mesh.tets[t].n[f];
      if (n < 0) {
        ++boundary;
        continue;
      }
      const PrayTet& o = mesh.tets[size_t(n >> 2)];
      ASSERT_EQ(o.n[n & 3], int32_t(t << 2) | f);
      std::set<int> a, b;
      for (int k = 0; k < 3; ++k) {
        a.insert(mesh.tets[t].v[pray_face_local_vertex(f, k)]);
        b.insert(o.v[pray_face_local_vertex(n & 3, k)]);
      }
      ASSERT_EQ(a, b);
    }
  EXPECT_EQ(boundary, mesh.external_faces.size());
}

// Median |index difference| between face neighbours: small when neighbours
// lie close in memory.
double median_neighbour_distance(const TetMesh& mesh) {
  std::vector<double> d;
  for (size_t t = 0; t < mesh.tets.size(); ++t)
    for (int f = 0; f < 4; ++f)
      if (mesh.tets[t].n[f] >= 0)
        d.push_back(std::fabs(double(mesh.tets[t].n[f] >> 2) - double(t)));
  std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(d.size() / 2), d.end());
  return d[d.size() / 2];
}

// A file-like mesh (cells and vertices in random order, >= 32 K cells) comes
// out in space-filling order: the same cells and field, consistent adjacency,
// neighbours close in memory.  The built-in scenes keep their numbering.
TEST(Mesh, LargeFilesAreRenumberedInSpaceFillingOrder) {
  const RawMesh scene = make_scene("cube:20");  // 48 K tets
  ASSERT_TRUE(scene.spatially_ordered);
  RawMesh shuffled = scene;
  shuffled.spatially_ordered = false;
  std::mt19937 rng(3);
  const size_t nv = scene.vertex_count(), nt = scene.tet_count();
  std::vector<int32_t> vperm(nv);
  std::iota(vperm.begin(), vperm.end(), 0);
  std::shuffle(vperm.begin(), vperm.end(), rng);
  for (size_t i = 0; i < nv; ++i) {
    for (int k = 0; k < 3; ++k)
      shuffled.xyz[3 * size_t(vperm[i]) + size_t(k)] = scene.xyz[3 * i + size_t(k)];
    shuffled.scalar[size_t(vperm[i])] = scene.scalar[i];
  }
  std::vector<size_t> tperm(nt);
  std::iota(tperm.begin(), tperm.end(), size_t(0));
  std::shuffle(tperm.begin(), tperm.end(), rng);
  for (size_t i = 0; i < nt; ++i)
    for (int k = 0; k < 4; ++k)
      shuffled.tets[4 * tperm[i] + size_t(k)] = vperm[size_t(scene.tets[4 * i + size_t(k)])];

  const TetMesh kept = build_mesh(scene), ordered = build_mesh(shuffled);
  // the scene: the generator's numbering, untouched
  for (int k = 0; k < 4; ++k) {
    std::set<int32_t> a(kept.tets[0].v, kept.tets[0].v + 4);
    EXPECT_EQ(a.count(scene.tets[size_t(k)]), 1u);
  }
  // the file: same cells, same field, consistent, and local again
  ASSERT_EQ(ordered.tets.size(), kept.tets.size());
  EXPECT_EQ(ordered.external_faces.size(), kept.external_faces.size());
  expect_consistent_adjacency(ordered);
  std::multiset<std::array<float, 4>> ka, oa;
  for (const auto& v : kept.vertices) ka.insert({v.x, v.y, v.z, v.s});
  for (const auto& v : ordered.vertices) oa.insert({v.x, v.y, v.z, v.s});
  EXPECT_EQ(ka, oa);
  const TetMesh random_order = [&] {
    RawMesh r = shuffled;
    r.spatially_ordered = true;  // as if ordered: the shuffle kept
    return build_mesh(r);
  }();
  const double random_d = median_neighbour_distance(random_order);
  const double ordered_d = median_neighbour_distance(ordered);
  const double scene_d = median_neighbour_distance(kept);  // 3, 14035, 8 when written
  EXPECT_GT(random_d, double(nt) / 8);
  EXPECT_LT(ordered_d, random_d / 100);
  EXPECT_LE(ordered_d, 4 * scene_d);
}

TEST(Mesh, SingleTetHasFourBoundaryFacesAndNormalisedScalar) {
  const TetMesh m = build_mesh(single_tet());
  EXPECT_EQ(m.tets.size(), 1u);
  EXPECT_EQ(m.external_faces.size(), 4u);
  EXPECT_FLOAT_EQ(m.vertices[3].s, 1.0f);
  EXPECT_FLOAT_EQ(m.vertices[1].s, 1.0f / 3.0f);
  EXPECT_DOUBLE_EQ(m.scalar_max, 3.0);
  EXPECT_LE(m.bytes_per_tet(), 64.0 * 4);  // tiny meshes: vertices dominate
}

TEST(Mesh, NegativeTetIsReorientedAndCounted) {
  RawMesh r = single_tet();
  r.tets = {0, 2, 1, 3};
  const TetMesh m = build_mesh(r);
  EXPECT_EQ(m.report.reoriented_tets, 1);
  const PrayTet& t = m.tets[0];
  const float* p[4];
  for (int k = 0; k < 4; ++k) p[k] = &r.xyz[3 * size_t(t.v[k])];
  EXPECT_GT(tet_volume6(p[0], p[1], p[2], p[3]), 0);
}

TEST(Mesh, OutwardFaceOrderOfPositiveTet) {
  // The face table of types.h: outward normals for a positive tet.
  RawMesh r = single_tet();
  const TetMesh m = build_mesh(r);
  const float centre[3] = {0.25f, 0.25f, 0.25f};
  for (int f = 0; f < 4; ++f) {
    const float* a = &r.xyz[3 * size_t(pray_face_local_vertex(f, 0))];
    const float* b = &r.xyz[3 * size_t(pray_face_local_vertex(f, 1))];
    const float* c = &r.xyz[3 * size_t(pray_face_local_vertex(f, 2))];
    // The centroid lies behind every outward-oriented face.
    EXPECT_LT(tet_volume6(a, b, c, centre), 0) << "face " << f;
  }
}

TEST(Mesh, ZeroVolumeFailsWithRecordUnlessRepaired) {
  RawMesh r = single_tet();
  r.add_vertex(0.5f, 0.5f, 0, 0);
  r.tets.insert(r.tets.end(), {0, 1, 2, 4});  // flat: all in z = 0
  try {
    build_mesh(r);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cell 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("zero volume"), std::string::npos) << e.what();
  }
  const TetMesh m = build_mesh(r, BuildOptions{true, false});
  EXPECT_EQ(m.tets.size(), 1u);
  EXPECT_EQ(m.report.dropped_tets, 1);
}

TEST(Mesh, RepeatedVertexAndBadIndexFail) {
  RawMesh r = single_tet();
  r.tets = {0, 1, 1, 3};
  EXPECT_THROW(build_mesh(r), InputError);
  r.tets = {0, 1, 2, 7};
  try {
    build_mesh(r);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos);
  }
}

TEST(Mesh, NonFiniteCoordinateFails) {
  RawMesh r = single_tet();
  r.xyz[4] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(build_mesh(r), InputError);
  r = single_tet();
  r.scalar[2] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(build_mesh(r), InputError);
}

TEST(Mesh, FaceSharedByThreeTetsIsNonManifold) {
  RawMesh r = single_tet();
  r.add_vertex(0, 0, -1, 0);
  r.add_vertex(0.1f, 0.1f, -1, 0);
  r.tets.insert(r.tets.end(), {0, 2, 1, 4, 0, 2, 1, 5});  // both below face (0,1,2)
  EXPECT_THROW(build_mesh(r), InputError);
  const TetMesh lenient = build_mesh(r, BuildOptions{false, true});
  EXPECT_EQ(lenient.report.non_manifold_faces, 1);
  const TetMesh repaired = build_mesh(r, BuildOptions{true, false});
  EXPECT_EQ(repaired.tets.size(), 2u);
  expect_consistent_adjacency(repaired);
}

TEST(Mesh, HexahedraShareTheirFaces) {
  // Two hexahedra side by side in a 2x1x1 grid, ids not in grid order.
  RawMesh r;
  r.source = "two hexes";
  const int ids[3][2][2] = {{{5, 2}, {9, 0}}, {{11, 3}, {7, 1}}, {{4, 10}, {6, 8}}};  // [i][j][k]
  std::vector<std::array<float, 3>> pos(12);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) pos[size_t(ids[i][j][k])] = {float(i), float(j), float(k)};
  for (const auto& p : pos) r.add_vertex(p[0], p[1], p[2], p[0]);
  for (int i = 0; i < 2; ++i)
    r.add_hexahedron({ids[i][0][0], ids[i + 1][0][0], ids[i + 1][1][0], ids[i][1][0], ids[i][0][1],
                      ids[i + 1][0][1], ids[i + 1][1][1], ids[i][1][1]});
  const TetMesh m = build_mesh(r);
  EXPECT_EQ(m.tets.size(), 12u);
  EXPECT_EQ(m.report.reoriented_tets, 0);
  // Boundary of a 2x1x1 box: 10 unit squares, 2 triangles each.
  EXPECT_EQ(m.external_faces.size(), 20u);
  expect_consistent_adjacency(m);
}

TEST(Mesh, ScenesAreClosedManifoldsWithExpectedBoundary) {
  for (const char* spec : {"cube:4", "shell:8", "post:6"}) {
    const TetMesh m = build_mesh(make_scene(spec));
    SCOPED_TRACE(spec);
    EXPECT_EQ(m.report.reoriented_tets, 0);
    EXPECT_EQ(m.report.degenerate_tets, 0);
    expect_consistent_adjacency(m);
    EXPECT_LE(m.bytes_per_tet(), 64.0);
  }
  const TetMesh cube = build_mesh(make_scene("cube:4"));
  EXPECT_EQ(cube.tets.size(), 6u * 64u);
  EXPECT_EQ(cube.external_faces.size(), 6u * 16u * 2u);
}

TEST(Mesh, SceneErrors) {
  EXPECT_THROW(make_scene("torus:3"), InputError);
  EXPECT_THROW(make_scene("cube:0"), InputError);
  EXPECT_THROW(make_scene("cube:x"), InputError);
}

// Folded cells pass the topology checks: tets 0 and 1 share face (0, 1, 2)
// with both apexes above it, so they overlap (a ray crossing the face walks
// into a cell it is not in).  pray info counts them, render refuses them,
// --repair drops one of the two.
TEST(Mesh, FoldedCellsAreCountedRefusedOrDropped) {
  RawMesh r = single_tet();
  r.add_vertex(0.2f, 0.2f, 0.5f, 4);
  r.tets.insert(r.tets.end(), {0, 1, 2, 4});
  r.tet_record = {7, 8};
  try {
    build_mesh(r);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("test: cell 1 (line 8): a folded cell"), std::string::npos)
        << e.what();
  }
  const TetMesh lenient = build_mesh(r, BuildOptions{false, true});
  EXPECT_EQ(lenient.report.folded_tets, 2);
  EXPECT_EQ(lenient.report.non_manifold_faces, 0);
  const TetMesh repaired = build_mesh(r, BuildOptions{true, false});
  EXPECT_EQ(repaired.tets.size(), 1u);
  EXPECT_EQ(repaired.report.dropped_tets, 1);
  expect_consistent_adjacency(repaired);
  // The same two tets on opposite sides of the face are a valid mesh.
  RawMesh ok = single_tet();
  ok.add_vertex(0.2f, 0.2f, -0.5f, 4);
  ok.tets.insert(ok.tets.end(), {0, 1, 2, 4});
  EXPECT_EQ(build_mesh(ok).report.folded_tets, 0);
}

// A twisted hexahedron (top face given in the wrong turn: 4 5 6 7 -> 4 7 6 5)
// splits into tetrahedra of both orientations, which overlap.
TEST(Mesh, TwistedHexahedraAreCountedRefusedOrDropped) {
  RawMesh r;
  r.source = "hex";
  for (int i = 0; i < 8; ++i) {
    const int x = (i == 1 || i == 2 || i == 5 || i == 6),
              y = (i == 2 || i == 3 || i == 6 || i == 7);
    r.add_vertex(float(x), float(y), float(i >= 4), 0);
  }
  RawMesh good = r;
  good.add_hexahedron({0, 1, 2, 3, 4, 5, 6, 7}, 12);
  EXPECT_TRUE(good.twisted_hexahedra.empty());
  EXPECT_EQ(build_mesh(good).report.twisted_hexahedra, 0);
  r.add_hexahedron({0, 1, 2, 3, 4, 7, 6, 5}, 12);
  ASSERT_EQ(r.twisted_hexahedra.size(), 1u);
  try {
    build_mesh(r);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hex: cell 0 (line 12): a twisted hexahedron"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(build_mesh(r, BuildOptions{false, true}).report.twisted_hexahedra, 1);
  EXPECT_THROW(build_mesh(r, BuildOptions{true, false}), InputError);  // nothing left
  // Every scene's hexahedra are whole.
  for (const char* spec : {"cube:4", "shell:8", "post:6", "demo"})
    EXPECT_TRUE(make_scene(spec).twisted_hexahedra.empty()) << spec;
}

TEST(Mesh, CoincidentVerticesAndFacesAreCountedAndMergedByRepair) {
  const TetMesh crack = build_mesh(test::cracked_cubes(true), BuildOptions{false, true});
  EXPECT_EQ(crack.report.coincident_vertices, 4);
  EXPECT_EQ(crack.report.coincident_faces, 4);  // 2 triangles on each side
  EXPECT_EQ(crack.external_faces.size(), 24u);  // each cube closed, the crack twice
  const TetMesh merged = build_mesh(test::cracked_cubes(true), BuildOptions{true, false});
  EXPECT_EQ(merged.report.merged_vertices, 4);
  EXPECT_EQ(merged.report.coincident_faces, 0);
  EXPECT_EQ(merged.external_faces.size(), 20u);
  expect_consistent_adjacency(merged);
  EXPECT_EQ(build_mesh(test::cracked_cubes(false)).report.coincident_vertices, 0);
}

}  // namespace
}  // namespace pray
