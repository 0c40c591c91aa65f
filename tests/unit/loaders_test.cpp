// tests/unit/loaders_test.cpp — the .off, .vtk and TetGen loaders: what they
// read, that every VTK layout gives the same mesh, and that bad input is an
// InputError with one line naming the file, the line or record and the problem.
#include "mesh/loaders.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "mesh/mesh.h"
#include "test_support.h"

namespace pray {
namespace {

namespace fs = std::filesystem;

const std::string& scratch() {
  static const std::string dir = test::temp_dir("loaders");
  return dir;
}

std::string write(const std::string& name, const std::string& text) {
  return test::write_file(scratch() + "/" + name, text);
}

// Runs `load`, expects an InputError whose message is one line starting with
// `path`, and returns the message (empty on failure).
std::string error_of(const std::function<void()>& load, const std::string& path) {
  try {
    load();
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
    return message;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
    return "";
  }
  ADD_FAILURE() << "no InputError for " << path;
  return "";
}

#define EXPECT_CONTAINS(text, phrase) \
  EXPECT_NE(std::string(text).find(phrase), std::string::npos) << "in: " << (text)

// The unit cube split into 6 tetrahedra around its diagonal 0-6 (all
// positively oriented), scalar x + 2y + 3z.
const std::vector<float> kCubeXyz = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0,
                                     0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
const std::vector<float> kCubeScalar = {0, 1, 3, 2, 3, 4, 6, 5};
const std::vector<int32_t> kCubeTets = {0, 1, 2, 6, 0, 2, 3, 6, 0, 3, 7, 6,
                                        0, 7, 4, 6, 0, 4, 5, 6, 0, 5, 1, 6};

// --- .off ---------------------------------------------------------------------------------

std::string cube_off(bool with_scalar) {
  std::string text = "# unit cube\nOFF\n8 6\n";
  for (size_t i = 0; i < 8; ++i) {
    for (size_t k = 0; k < 3; ++k) text += std::to_string(int(kCubeXyz[3 * i + k])) + " ";
    if (with_scalar) text += std::to_string(int(kCubeScalar[i]));
    text += "\n";
    if (i == 3) text += "\n# blank line and comment inside the vertices\n";
  }
  for (size_t t = 0; t < 6; ++t) {
    for (size_t k = 0; k < 4; ++k) text += std::to_string(kCubeTets[4 * t + k]) + " ";
    text += "# cell " + std::to_string(t) + "\n";
  }
  return text;
}

TEST(OffLoader, ReadsVerticesScalarsAndTetrahedra) {
  const std::string path = write("cube.off", cube_off(true));
  const RawMesh raw = load_off(path);
  EXPECT_EQ(raw.source, path);
  EXPECT_EQ(raw.xyz, kCubeXyz);
  EXPECT_EQ(raw.scalar, kCubeScalar);
  EXPECT_EQ(raw.tets, kCubeTets);
  // Lines: comment, OFF, counts, 4 vertices, blank, comment, 4 vertices, then the cells.
  ASSERT_EQ(raw.tet_record.size(), 6u);
  EXPECT_EQ(raw.tet_record.front(), 14);
  EXPECT_EQ(raw.tet_record.back(), 19);
  const TetMesh mesh = build_mesh(raw);
  EXPECT_EQ(mesh.tets.size(), 6u);
  EXPECT_EQ(mesh.external_faces.size(), 12u);
  EXPECT_EQ(mesh.report.reoriented_tets, 0);
}

TEST(OffLoader, MissingScalarColumnGivesNoScalar) {
  const RawMesh raw = load_off(write("noscalar.off", cube_off(false)));
  EXPECT_EQ(raw.xyz, kCubeXyz);
  EXPECT_TRUE(raw.scalar.empty());
  EXPECT_EQ(raw.field, "");
}

TEST(OffLoader, AcceptsCountsWithoutOrAfterTheOffKeyword) {
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 1 2 3\n";
  EXPECT_EQ(load_off(write("bare.off", "4 1\n" + body)).tet_count(), 1u);
  EXPECT_EQ(load_off(write("inline.off", "OFF 4 1\n" + body)).tet_count(), 1u);
  const RawMesh crlf = load_off(write("crlf.off",
                                      "4 1\r\n0 0 0 1\r\n1 0 0 2\r\n0 1 0 3\r\n"
                                      "0 0 1 4\r\n0 1 2 3\r\n"));
  EXPECT_EQ(crlf.scalar, (std::vector<float>{1, 2, 3, 4}));
}

struct BadCase {
  const char* name;
  const char* text;
  const char* phrase;  // the message must contain it
};

// A comment line that keeps the 2-bytes-per-number claim check from firing
// before the problem a tiny fixture is about (real files have longer numbers).
const std::string kPadding = "# " + std::string(200, '-') + "\n";

void expect_bad_off(const BadCase& c) {
  const std::string path = write(std::string(c.name) + ".off", c.text + kPadding);
  const std::string message = error_of([&] { load_off(path); }, path);
  EXPECT_CONTAINS(message, c.phrase) << " (case " << c.name << ")";
}

TEST(OffLoader, RejectsBadInputWithOneLineNamingFileLineAndProblem) {
  const BadCase cases[] = {
      {"empty", "", "line 1: empty file"},
      {"comments_only", "# nothing\n\n", "empty file"},
      {"header_fields", "4 1 7\n", "line 1: expected the header 'nverts ntets'"},
      {"negative_count", "-4 1\n", "vertex count is negative"},
      {"garbage_count", "four 1\n", "vertex count is not an integer: 'four'"},
      {"absurd_count", "1000000000000 1\n0 0 0\n",
       "line 1: header claims 1000000000000 vertices but the file has only 209 bytes left"},
      {"absurd_tets", "1 1000000000\n0 0 0\n",
       "header claims 1000000000 tetrahedra but the file has only"},
      {"truncated_vertices", "4 1\n0 0 0\n1 0 0\n", "truncated: expected 4 vertices, found 2"},
      {"truncated_tets", "4 3\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 1 2 3\n0 1 2 3\n",
       "truncated: expected 3 tetrahedra, found 2"},
      {"trailing_records", "4 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 1 2 3\n0 1 2 3\n",
       "line 7: more records than the header's 4 vertices and 1 tetrahedra"},
      {"mixed_scalar", "4 1\n0 0 0 1\n1 0 0\n0 1 0 1\n0 0 1 1\n0 1 2 3\n",
       "line 3: vertex has no scalar column but the first vertex has one"},
      {"vertex_fields", "4 1\n0 0 0 1 2\n",
       "line 2: expected a vertex 'x y z [s]', found 5 fields"},
      {"tet_fields", "4 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n4 0 1 2 3\n",
       "line 6: expected a tetrahedron 'a b c d', found 5 fields"},
      {"index_range", "4 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 1 2 99\n",
       "line 6: vertex index 99 out of range [0, 4)"},
      {"negative_index", "4 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 -1 2 3\n",
       "vertex index -1 out of range [0, 4)"},
      {"float_index", "4 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 1 2 3.5\n",
       "vertex index is not an integer: '3.5'"},
      {"garbage_coordinate", "4 1\n0 0 0\n1 abc 0\n", "line 3: coordinate is not a number: 'abc'"},
      {"trailing_garbage", "4 1\n0 0 0\n1 0x 0\n", "coordinate is not a number: '0x'"},
      {"nan", "4 1\n0 0 0\nnan 0 0\n", "line 3: NaN coordinate"},
      {"inf", "4 1\n0 0 0\n1 -inf 0\n", "line 3: infinite coordinate"},
      {"float_overflow", "4 1\n0 0 0\n1e300 0 0\n", "coordinate 1e+300 is out of float range"},
      {"nan_scalar", "4 1\n0 0 0 nan\n", "line 2: NaN scalar"},
  };
  for (const auto& c : cases) expect_bad_off(c);
}

TEST(OffLoader, GeometricProblemsAreLeftToBuildMeshWhichNamesTheLine) {
  // Line 7 repeats a vertex, line 8 is flat, line 9 is negatively oriented.
  const std::string path = write("geometry.off",
                                 "5 3\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 1 0\n"
                                 "0 1 1 3\n0 1 2 4\n0 2 1 3\n");
  const RawMesh raw = load_off(path);
  const std::string message = error_of([&] { build_mesh(raw); }, path);
  EXPECT_CONTAINS(message, "(line 7)");
  EXPECT_CONTAINS(message, "repeated vertex");
  const TetMesh counted = build_mesh(raw, BuildOptions{false, true});
  EXPECT_EQ(counted.report.degenerate_tets, 2);
  EXPECT_EQ(counted.report.reoriented_tets, 1);
}

TEST(OffLoader, NonManifoldFaceIsReportedByBuildMesh) {
  // Three tetrahedra on the face (0, 1, 2).
  const std::string path = write("nonmanifold.off",
                                 "6 3\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 -1\n0.2 0.2 2\n"
                                 "0 1 2 3\n0 2 1 4\n0 1 2 5\n");
  const RawMesh raw = load_off(path);
  const std::string message = error_of([&] { build_mesh(raw); }, path);
  EXPECT_CONTAINS(message, "shared by more than two cells");
  EXPECT_EQ(build_mesh(raw, BuildOptions{false, true}).report.non_manifold_faces, 1);
}

// --- TetGen -------------------------------------------------------------------------------

TEST(TetGenLoader, ReadsOneBasedNodesWithAttributesAndMarkers) {
  write("one.node",
        "# nodes\n5 3 2 1\n"
        "1 0 0 0 10 -1 1\n2 1 0 0 11 -1 1\n3 0 1 0 12 -1 0\n4 0 0 1 13 -1 1\n"
        "5 1 1 1 14 -1 0\n# Generated by tetgen\n");
  write("one.ele", "2 4 1\n1 1 2 3 4 7\n2 2 3 4 5 7\n");
  const RawMesh from_node = load_tetgen(scratch() + "/one.node");
  const RawMesh from_ele = load_tetgen(scratch() + "/one.ele");
  for (const RawMesh* raw : {&from_node, &from_ele}) {
    EXPECT_EQ(raw->vertex_count(), 5u);
    EXPECT_EQ(raw->scalar, (std::vector<float>{10, 11, 12, 13, 14}));
    EXPECT_EQ(raw->tets, (std::vector<int32_t>{0, 1, 2, 3, 1, 2, 3, 4}));
    EXPECT_EQ(raw->tet_record, (std::vector<int64_t>{2, 3}));
    EXPECT_EQ(raw->source, scratch() + "/one.ele");
  }
  EXPECT_EQ(build_mesh(from_node).tets.size(), 2u);
}

TEST(TetGenLoader, ReadsZeroBasedNodesAndTenNodeTetrahedra) {
  write("ten.node", "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n");
  write("ten.ele", "1 10\n0 0 1 2 3 9 9 9 9 9 9\n");
  const RawMesh raw = load_tetgen(scratch() + "/ten.ele");
  EXPECT_TRUE(raw.scalar.empty());
  EXPECT_EQ(raw.tets, (std::vector<int32_t>{0, 1, 2, 3}));
}

TEST(TetGenLoader, RejectsBadInput) {
  struct Case {
    const char* name;
    const char* node;
    const char* ele;
    const char* bad_file;  // "node" or "ele"
    const char* phrase;
  };
  const char* good_node = "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n";
  const char* good_ele = "1 4 0\n0 0 1 2 3\n";
  const Case cases[] = {
      {"empty_node", "", good_ele, "node", "line 1: empty file"},
      {"dim2", "4 2 0 0\n", good_ele, "node", "only 3-dimensional nodes"},
      {"first_id", "2 3 0 0\n5 0 0 0\n6 1 0 0\n", good_ele, "node",
       "first node id must be 0 or 1, found 5"},
      {"sequence", "3 3 0 0\n0 0 0 0\n2 1 0 0\n", good_ele, "node",
       "line 3: node id 2 out of sequence, expected 1"},
      {"fields", "4 3 1 0\n0 0 0 0\n", good_ele, "node", "line 2: expected 5 fields, found 4"},
      {"truncated_node", "4 3 0 0\n0 0 0 0\n", good_ele, "node",
       "truncated: expected 4 nodes, found 1"},
      {"absurd_node", "1000000000000 3 0 0\n0 0 0 0\n", good_ele, "node",
       "header claims 1000000000000 nodes but the file has only"},
      {"absurd_attributes", "1 3 1000000000 0\n0 0 0 0\n", good_ele, "node",
       "header claims 1000000000 attributes per node"},
      {"nan_node", "4 3 0 0\n0 0 0 0\n1 nan 0 0\n", good_ele, "node", "line 3: NaN coordinate"},
      {"extra_node", "1 3 0 0\n0 0 0 0\n1 1 0 0\n", good_ele, "node",
       "line 3: more records than the header's 1 nodes"},
      {"index_range", good_node, "1 4 0\n0 0 1 2 4\n", "ele",
       "line 2: vertex index 4 out of range [0, 4)"},
      {"nodes_per_tet", good_node, "1 8 0\n", "ele", "nodes per tetrahedron must be 4 or 10"},
      {"truncated_ele", good_node, "2 4 0\n0 0 1 2 3\n", "ele",
       "truncated: expected 2 tetrahedra, found 1"},
      {"garbage_ele", good_node, "1 4 0\n0 0 1 x 3\n", "ele",
       "vertex index is not an integer: 'x'"},
  };
  for (const auto& c : cases) {
    const std::string stem = scratch() + "/bad_" + c.name;
    test::write_file(stem + ".node", c.node + kPadding);
    test::write_file(stem + ".ele", c.ele + kPadding);
    const std::string bad = stem + "." + c.bad_file;
    const std::string message = error_of([&] { load_tetgen(stem + ".node"); }, bad);
    EXPECT_CONTAINS(message, c.phrase) << " (case " << c.name << ")";
  }
  // One-based node ids are reported in the file's own numbering.
  test::write_file(scratch() + "/base1.node", "4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n");
  test::write_file(scratch() + "/base1.ele", "1 4 0\n1 0 1 2 3\n");
  EXPECT_CONTAINS(
      error_of([&] { load_tetgen(scratch() + "/base1.ele"); }, scratch() + "/base1.ele"),
      "vertex index 0 out of range [1, 5)");
  // The partner file must exist.
  test::write_file(scratch() + "/alone.node", good_node);
  EXPECT_CONTAINS(
      error_of([&] { load_tetgen(scratch() + "/alone.node"); }, scratch() + "/alone.ele"),
      "cannot open");
}

// --- VTK: a test-side writer for both layouts, ASCII and big-endian BINARY -------------------

struct CellList {
  std::vector<int> types;
  std::vector<std::vector<int64_t>> ids;
};

// Writes values as ASCII tokens or big-endian binary, each array ending with
// a newline, as VTK's writer does.
class VtkText {
 public:
  explicit VtkText(bool binary) : binary_(binary) {}
  void line(const std::string& text) { out_ += text + "\n"; }
  void ints(const std::vector<int64_t>& values, int bytes) {
    for (size_t i = 0; i < values.size(); ++i) {
      if (binary_)
        big_endian(uint64_t(values[i]), bytes);
      else
        out_ += (i ? " " : "") + std::to_string(values[i]);
    }
    out_ += "\n";
  }
  void reals(const std::vector<double>& values, int bytes) {
    for (size_t i = 0; i < values.size(); ++i) {
      if (binary_ && bytes == 4) {
        const float f = float(values[i]);
        uint32_t bits;
        std::memcpy(&bits, &f, 4);
        big_endian(bits, 4);
      } else if (binary_) {
        uint64_t bits;
        std::memcpy(&bits, &values[i], 8);
        big_endian(bits, 8);
      } else {
        char text[32];
        std::snprintf(text, sizeof text, "%s%.17g", i ? " " : "", values[i]);
        out_ += text;
      }
    }
    out_ += "\n";
  }
  const std::string& str() const { return out_; }

 private:
  void big_endian(uint64_t bits, int bytes) {
    for (int i = bytes - 1; i >= 0; --i) out_.push_back(char((bits >> (8 * i)) & 0xff));
  }
  bool binary_;
  std::string out_;
};

std::vector<double> as_doubles(const std::vector<float>& v) {
  return {v.begin(), v.end()};
}

// The header, POINTS, CELLS (4.2 or 5.1 layout) and CELL_TYPES of a mesh; the
// caller appends attribute sections.
VtkText vtk_geometry(const std::vector<float>& xyz, const CellList& cells, bool binary,
                     bool layout51) {
  VtkText out(binary);
  out.line(std::string("# vtk DataFile Version ") + (layout51 ? "5.1" : "4.2"));
  out.line("written by loaders_test");
  out.line(binary ? "BINARY" : "ASCII");
  out.line("DATASET UNSTRUCTURED_GRID");
  // 5.1 files here use double points, 4.2 files float: both must read the same.
  out.line("POINTS " + std::to_string(xyz.size() / 3) + (layout51 ? " double" : " float"));
  out.reals(as_doubles(xyz), layout51 ? 8 : 4);
  std::vector<int64_t> offsets{0}, connectivity, flat;
  for (const auto& cell : cells.ids) {
    connectivity.insert(connectivity.end(), cell.begin(), cell.end());
    offsets.push_back(int64_t(connectivity.size()));
    flat.push_back(int64_t(cell.size()));
    flat.insert(flat.end(), cell.begin(), cell.end());
  }
  if (layout51) {
    out.line("CELLS " + std::to_string(offsets.size()) + " " + std::to_string(connectivity.size()));
    out.line("OFFSETS vtktypeint64");
    out.ints(offsets, 8);
    out.line("CONNECTIVITY vtktypeint64");
    out.ints(connectivity, 8);
  } else {
    out.line("CELLS " + std::to_string(cells.ids.size()) + " " + std::to_string(flat.size()));
    out.ints(flat, 4);
  }
  out.line("CELL_TYPES " + std::to_string(cells.types.size()));
  out.ints(std::vector<int64_t>(cells.types.begin(), cells.types.end()), 4);
  return out;
}

CellList cube_cells_with_triangle() {
  CellList cells;
  for (size_t t = 0; t < 6; ++t) {
    cells.types.push_back(10);
    cells.ids.push_back(
        {kCubeTets.begin() + std::ptrdiff_t(4 * t), kCubeTets.begin() + std::ptrdiff_t(4 * t + 4)});
    if (t == 2) {  // a boundary triangle in the middle, to be skipped
      cells.types.push_back(5);
      cells.ids.push_back({0, 1, 2});
    }
  }
  return cells;
}

std::string cube_vtk(bool binary, bool layout51) {
  VtkText out = vtk_geometry(kCubeXyz, cube_cells_with_triangle(), binary, layout51);
  out.line("POINT_DATA 8");
  out.line("SCALARS temperature float 1");
  out.line("LOOKUP_TABLE default");
  out.reals(as_doubles(kCubeScalar), 4);
  return out.str();
}

TEST(VtkLoader, AllFourLayoutsGiveTheSameMesh) {
  for (const bool binary : {false, true})
    for (const bool layout51 : {false, true}) {
      const std::string name = std::string("cube_") + (binary ? "binary" : "ascii") +
                               (layout51 ? "_51" : "_42") + ".vtk";
      SCOPED_TRACE(name);
      testing::internal::CaptureStderr();
      const RawMesh raw = load_vtk(write(name, cube_vtk(binary, layout51)));
      EXPECT_CONTAINS(testing::internal::GetCapturedStderr(), "skipped 1 cell of lower dimension");
      EXPECT_EQ(raw.xyz, kCubeXyz);
      EXPECT_EQ(raw.scalar, kCubeScalar);
      EXPECT_EQ(raw.field, "temperature");
      EXPECT_EQ(raw.tets, kCubeTets);
      // ASCII files keep each tet's line (4.2: one record per line; 5.1: the
      // line of its first connectivity id); binary ones none.  All values of
      // an array are on one line here: cells on line 8 (4.2) or 11 (5.1).
      if (binary) {
        EXPECT_TRUE(raw.tet_record.empty());
      } else if (layout51) {
        EXPECT_EQ(raw.tet_record, std::vector<int64_t>(6, 11));
      } else {
        EXPECT_EQ(raw.tet_record, std::vector<int64_t>(6, 8));
      }
      EXPECT_EQ(build_mesh(raw).external_faces.size(), 12u);
    }
}

TEST(VtkLoader, SkipsLowerDimensionalCellsWithOneWarning) {
  CellList cells = cube_cells_with_triangle();
  cells.types.insert(cells.types.end(), {1, 3, 9});
  cells.ids.push_back({4});
  cells.ids.push_back({4, 5});
  cells.ids.push_back({0, 1, 2, 3});
  const std::string path =
      write("mixed_dims.vtk", vtk_geometry(kCubeXyz, cells, false, true).str());
  testing::internal::CaptureStderr();
  const RawMesh raw = load_vtk(path);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(raw.tets, kCubeTets);
  // One line for the skipped cells, one for the missing arrays.
  EXPECT_CONTAINS(err, "skipped 4 cells of lower dimension");
  EXPECT_CONTAINS(err, "no data arrays: rendering the geometry with a constant scalar");
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 2) << err;
}

// Two unit hexahedra side by side, sharing the face x = 1.
const std::vector<float> kTwoHexXyz = {0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0,
                                       0, 0, 1, 1, 0, 1, 2, 0, 1, 0, 1, 1, 1, 1, 1, 2, 1, 1};

TEST(VtkLoader, HexahedraAreSplitSoNeighboursShareTheirFaces) {
  CellList cells;
  cells.types = {12, 12};
  cells.ids = {{0, 1, 4, 3, 6, 7, 10, 9}, {1, 2, 5, 4, 7, 8, 11, 10}};
  for (const bool binary : {false, true}) {
    const std::string path = write(binary ? "hex_b.vtk" : "hex_a.vtk",
                                   vtk_geometry(kTwoHexXyz, cells, binary, !binary).str());
    const RawMesh raw = load_vtk(path);
    EXPECT_EQ(raw.tet_count(), 12u);
    EXPECT_EQ(raw.tet_record.size(), binary ? 0u : 12u);
    const TetMesh mesh = build_mesh(raw);
    // The 2x1x1 box has 10 unit squares on its boundary, 2 triangles each; the
    // shared square's triangles are interior.
    EXPECT_EQ(mesh.external_faces.size(), 20u);
    EXPECT_EQ(mesh.report.non_manifold_faces, 0);
    EXPECT_EQ(mesh.report.reoriented_tets, 0);
  }
}

TEST(VtkLoader, VoxelsAreReadAsHexahedra) {
  CellList cells;
  cells.types = {11};
  cells.ids = {{0, 1, 3, 4, 6, 7, 9, 10}};  // lexicographic order of the left unit cube
  const RawMesh raw =
      load_vtk(write("voxel.vtk", vtk_geometry(kTwoHexXyz, cells, false, false).str()));
  EXPECT_EQ(raw.tet_count(), 6u);
  const TetMesh mesh = build_mesh(raw, BuildOptions{false, true});
  EXPECT_EQ(mesh.report.degenerate_tets, 0);
  EXPECT_EQ(mesh.external_faces.size(), 12u);
}

std::string repeat(const std::string& text, int times) {
  std::string out;
  for (int i = 0; i < times; ++i) out += text;
  return out;
}

// An ASCII 4.2 file with everything the loader must step over.
std::string rich_vtk() {
  return "# vtk DataFile Version 4.2\n"
         "title with # and POINTS in it\n"
         "ASCII\n"
         "DATASET UNSTRUCTURED_GRID\n"
         "FIELD FieldData 2\n"
         "TIME 1 1 double\n0.5\n"
         "CYCLE 1 1 int\n3\n"
         "POINTS 4 float\n0 0 0 1 0 0\n0 1 0 0 0 1\n"
         "METADATA\nINFORMATION 1\nNAME L2_NORM_RANGE LOCATION vtkDataArray\nDATA 2 0 1\n\n"
         "CELLS 1 5\n4 0 1 2 3\n"
         "CELL_TYPES 1\n10\n"
         "CELL_DATA 1\n"
         "SCALARS material int 1\nLOOKUP_TABLE default\n7\n"
         "VECTORS flow float\n1 2 3\n"
         "FIELD FieldData 1\nquality 1 1 double\n0.9\n"
         "POINT_DATA 4\n"
         "SCALARS rgb float 3\nLOOKUP_TABLE default\n1 2 3 4 5 6 7 8 9 10 11 12\n"
         "METADATA\nCOMPONENT_NAMES\nr\ng\nb\n\n"
         "VECTORS velocity double\n0 0 0 1 1 1 2 2 2 3 3 3\n"
         "NORMALS normals float\n0 0 1 0 0 1 0 0 1 0 0 1\n"
         "TEXTURE_COORDINATES uv 2 float\n0 0 1 0 0 1 1 1\n"
         "COLOR_SCALARS colour 4\n0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 1\n"
         "LOOKUP_TABLE my_table 2\n0 0 0 1 1 1 1 1\n"
         "TENSORS stress float\n" +
         repeat("1 ", 36) + "\n" +
         "GLOBAL_IDS ids vtkIdType\n0 1 2 3\n"
         "FIELD FieldData 3\n"
         "multi 2 4 float\n1 2 3 4 5 6 7 8\n"
         "pressure 1 4 double\n10 11 12 13\n"
         "METADATA\nINFORMATION 0\n\n"
         "my%20density 1 4 float\n0.1 0.2 0.3 0.4\n"
         "SCALARS flags unsigned_char 1\nLOOKUP_TABLE default\n1 0 1 0\n";
}

TEST(VtkLoader, StepsOverMetadataCellDataAndOtherAttributes) {
  const RawMesh raw = load_vtk(write("rich.vtk", rich_vtk()));
  EXPECT_EQ(raw.vertex_count(), 4u);
  EXPECT_EQ(raw.tets, (std::vector<int32_t>{0, 1, 2, 3}));
  EXPECT_EQ(raw.tet_record, (std::vector<int64_t>{19}));
  // The first 1-component point array; rgb and multi have 3 and 2 components.
  EXPECT_EQ(raw.field, "pressure");
  EXPECT_EQ(raw.scalar, (std::vector<float>{10, 11, 12, 13}));
}

TEST(VtkLoader, SelectsTheFieldByNameAndListsTheNamesWhenItIsMissing) {
  const std::string path = write("fields.vtk", rich_vtk());
  const RawMesh density = load_vtk(path, "my density");  // names are percent-decoded
  EXPECT_EQ(density.field, "my density");
  EXPECT_EQ(density.scalar, (std::vector<float>{0.1f, 0.2f, 0.3f, 0.4f}));
  EXPECT_EQ(load_vtk(path, "flags").scalar, (std::vector<float>{1, 0, 1, 0}));
  const std::string missing = error_of([&] { load_vtk(path, "nope"); }, path);
  EXPECT_CONTAINS(missing, "no point- or cell-data array named 'nope'");
  EXPECT_CONTAINS(missing, "available: rgb:magnitude|x|y|z, velocity:magnitude|x|y|z, ");
  EXPECT_CONTAINS(missing, "multi:magnitude|x|y, pressure, my density, flags, material (cell), ");
  EXPECT_CONTAINS(missing, "stress:magnitude|0|1|2|3|4|5|6|7|8, ");
  // A vector: its magnitude by default (ParaView's), or a component.
  const RawMesh speed = load_vtk(path, "velocity");
  EXPECT_EQ(speed.field, "velocity Magnitude");
  const float r3 = std::sqrt(3.0f);
  EXPECT_EQ(speed.scalar, (std::vector<float>{0, r3, 2 * r3, 3 * r3}));
  EXPECT_EQ(load_vtk(path, "velocity:magnitude").scalar, speed.scalar);
  EXPECT_EQ(load_vtk(path, "rgb:y").scalar, (std::vector<float>{2, 5, 8, 11}));
  EXPECT_EQ(load_vtk(path, "rgb:Z").field, "rgb Z");
  EXPECT_EQ(load_vtk(path, "rgb:0").scalar, (std::vector<float>{1, 4, 7, 10}));
  EXPECT_EQ(load_vtk(path, "multi:1").scalar, (std::vector<float>{2, 4, 6, 8}));
  EXPECT_EQ(load_vtk(path, "flow:x").cell_scalar, (std::vector<float>{1}));
  EXPECT_EQ(load_vtk(path, "pressure:x").scalar, (std::vector<float>{10, 11, 12, 13}));
  const std::string past = error_of([&] { load_vtk(path, "multi:z"); }, path);
  EXPECT_CONTAINS(past, "array multi has 2 components: no component 'z' (multi:magnitude|x|y)");
  const std::string scalar = error_of([&] { load_vtk(path, "pressure:y"); }, path);
  EXPECT_CONTAINS(scalar, "array pressure has 1 component: no component 'y'");
  const std::string coords = error_of([&] { load_vtk(path, "uv"); }, path);
  EXPECT_CONTAINS(coords, "array uv (texture coordinates) is not a scalar field");
  // --field finds cell data too: a value per tetrahedron, no point scalar.
  const RawMesh material = load_vtk(path, "material");
  EXPECT_EQ(material.field, "material");
  EXPECT_TRUE(material.scalar.empty());
  EXPECT_EQ(material.cell_scalar.size(), material.tet_count());
  // load_mesh_file passes the field through.
  EXPECT_EQ(load_mesh_file(path, "flags").field, "flags");
}

TEST(VtkLoader, MissingLookupTableLineAndNoPointDataAreAccepted) {
  CellList cells = cube_cells_with_triangle();
  cells.types.erase(cells.types.begin() + 3);  // the triangle
  cells.ids.erase(cells.ids.begin() + 3);
  const std::string geometry = vtk_geometry(kCubeXyz, cells, false, true).str();
  const RawMesh plain = load_vtk(write("plain.vtk", geometry));
  EXPECT_TRUE(plain.scalar.empty());
  EXPECT_EQ(plain.field, "");
  const RawMesh no_lut = load_vtk(write("nolut.vtk", geometry + "POINT_DATA 8\nSCALARS s double\n"
                                                                "0 1 3 2 3 4 6 5\n"));
  EXPECT_EQ(no_lut.scalar, kCubeScalar);
}

// Replaces the first occurrence of `from` in `text`.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

TEST(VtkLoader, RejectsBadAsciiInput) {
  const std::string v42 = cube_vtk(false, false), v51 = cube_vtk(false, true);
  const BadCase cases[] = {
      {"empty", "", "line 1: empty file"},
      {"not_vtk", "hello\n", "line 1: not a VTK legacy file"},
      {"format", "# vtk DataFile Version 4.2\nt\nXML\n", "line 3: expected ASCII or BINARY"},
      {"polydata", "# vtk DataFile Version 4.2\nt\nASCII\nDATASET POLYDATA\n",
       "line 4: DATASET POLYDATA is not supported"},
      {"no_dataset", "# vtk DataFile Version 4.2\nt\nASCII\n", "expected DATASET"},
      {"no_points",
       "# vtk DataFile Version 4.2\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n"
       "CELLS 0 0\nCELL_TYPES 0\n",
       "no POINTS section"},
  };
  for (const auto& c : cases) {
    const std::string path = write(std::string("bad_") + c.name + ".vtk", c.text);
    EXPECT_CONTAINS(error_of([&] { load_vtk(path); }, path), c.phrase) << c.name;
  }
  struct Edit {
    const char* name;
    std::string text;
    const char* phrase;
  };
  const Edit edits[] = {
      {"absurd_points", replaced(v42, "POINTS 8", "POINTS 1000000000000"),
       "line 5: POINTS claims 1000000000000 points but the file has only"},
      {"truncated_points", replaced(v42, "POINTS 8", "POINTS 9"),
       "truncated: POINTS ends after 24 of 27 values, at 'CELLS'"},
      {"garbage_coordinate", replaced(v42, "0 0 0 1 0 0", "0 0 0 1 abc 0"),
       "line 6: coordinate is not a number: 'abc'"},
      {"nan_coordinate", replaced(v42, "0 0 0 1 0 0", "0 0 0 1 nan 0"), "line 6: NaN coordinate"},
      {"inf_scalar", replaced(v42, "0 1 3 2 3 4 6 5", "0 1 3 2 inf 4 6 5"),
       "line 14: infinite scalar"},
      {"index_range", replaced(v42, "4 0 1 2 6", "4 0 1 2 99"),
       "line 8: vertex index 99 out of range [0, 8)"},
      {"cell_size", replaced(v42, "CELL_TYPES 7\n10 10 10 5", "CELL_TYPES 7\n10 10 10 10"),
       "line 8: cell 3: a tetrahedron needs 4 vertices, this one has 3"},
      {"cells_size_small", replaced(v42, "CELLS 7 34", "CELLS 7 33"),
       "line 8: cell 6 claims 4 vertices; CELLS has 3 values left"},
      {"cells_size_large",
       replaced(replaced(v42, "CELLS 7 34", "CELLS 7 35"), "\nCELL_TYPES", " 0\nCELL_TYPES"),
       "CELLS size 35 is larger than its 7 cells need (34 values)"},
      {"fewer_cells", replaced(v42, "CELLS 7 34", "CELLS 6 34"),
       "CELLS size 34 is larger than its 6 cells need (29 values)"},
      {"types_count", replaced(v42, "CELL_TYPES 7\n10", "CELL_TYPES 6\n10"),
       "CELL_TYPES has 6 cells but CELLS has 7"},
      {"extra_value", replaced(v42, "\nPOINT_DATA", " 10\nPOINT_DATA"),
       "unexpected value '10' where a keyword was expected"},
      {"wedge", replaced(v42, "CELL_TYPES 7\n10 10", "CELL_TYPES 7\n10 13"),
       "line 8: cell 1: a wedge needs 6 vertices, this one has 4"},
      {"hexagonal_prism", replaced(v42, "CELL_TYPES 7\n10 10", "CELL_TYPES 7\n10 16"),
       "line 10: cell 1 has VTK type 16 (hexagonal prism)"},
      {"polyhedron", replaced(v42, "CELL_TYPES 7\n10 10", "CELL_TYPES 7\n10 42"),
       "cell 1 has VTK type 42 (polyhedron)"},
      {"unknown_type", replaced(v42, "CELL_TYPES 7\n10 10", "CELL_TYPES 7\n10 200"),
       "cell 1 has unknown VTK cell type 200"},
      {"point_data_count", replaced(v42, "POINT_DATA 8", "POINT_DATA 7"),
       "line 11: POINT_DATA has 7 tuples but POINTS has 8 points"},
      {"field_tuples",
       replaced(rich_vtk(), "pressure 1 4 double\n10 11 12 13", "pressure 1 3 double\n10 11 12"),
       "array pressure has 3 tuples but POINT_DATA has 4"},
      {"unknown_keyword", replaced(v42, "POINT_DATA 8", "POINTDATA 8"),
       "unknown keyword 'POINTDATA'"},
      {"unknown_type_name", replaced(v42, "POINTS 8 float", "POINTS 8 quad"),
       "unknown data type 'quad'"},
      {"string_array", replaced(v42, "SCALARS temperature float 1", "SCALARS temperature string 1"),
       "arrays of type 'string' are not supported"},
      // Blank lines after the cut keep the claim check (2 bytes per number) quiet.
      {"truncated_end", v42.substr(0, v42.size() - 6) + std::string(20, '\n'),
       "truncated: unexpected end of file in SCALARS temperature (expected 8 values, found 5)"},
      {"no_cell_types", v42.substr(0, v42.find("CELL_TYPES")), "no CELL_TYPES section"},

      {"offsets_decrease",
       replaced(v51, "OFFSETS vtktypeint64\n0 4 8", "OFFSETS vtktypeint64\n0 4 3"),
       "line 9: offsets must not decrease: 3 after 4"},
      {"offsets_first", replaced(v51, "OFFSETS vtktypeint64\n0 4", "OFFSETS vtktypeint64\n1 4"),
       "the first offset must be 0"},
      {"offsets_last", replaced(v51, "CELLS 8 27", "CELLS 8 28"),
       "the last offset 27 does not match the connectivity size 28"},
      {"float_connectivity", replaced(v51, "CONNECTIVITY vtktypeint64", "CONNECTIVITY float"),
       "vertex index must have an integer type, not 'float'"},
      {"no_connectivity", replaced(v51, "CONNECTIVITY vtktypeint64", "CONNECTIONS vtktypeint64"),
       "expected CONNECTIVITY after OFFSETS"},
      {"truncated_connectivity",
       v51.substr(0, v51.find("CONNECTIVITY") + 30) + std::string(60, ' '),
       "unexpected end of file in CONNECTIVITY"},
  };
  for (const auto& e : edits) {
    const std::string path = write(std::string("edit_") + e.name + ".vtk", e.text);
    EXPECT_CONTAINS(error_of([&] { load_vtk(path); }, path), e.phrase) << e.name;
  }
}

TEST(VtkLoader, RejectsBadBinaryInputNamingSectionAndRecord) {
  const std::string v51 = cube_vtk(true, true), v42 = cube_vtk(true, false);
  // Big-endian bytes of values in the sample files.
  const std::string nan64("\x7f\xf8\0\0\0\0\0\0", 8), id99("\0\0\0\0\0\0\0\x63", 8);
  const std::string points_at = "POINTS 8 double\n";
  std::string nan_point = v51;
  nan_point.replace(nan_point.find(points_at) + points_at.size() + 3 * 8, 8,
                    nan64);  // x of point 1
  std::string bad_id = v51;
  const size_t conn = bad_id.find("CONNECTIVITY vtktypeint64\n") + 26;
  bad_id.replace(conn + 5 * 8, 8, id99);  // second id of cell 1
  std::string bad_id42 = v42;
  const size_t cells42 = bad_id42.find("CELLS 7 34\n") + 11;
  bad_id42.replace(cells42 + 7 * 4, 4, id99.substr(4));  // cell 1 is "4 0 2 3 6": its "2"
  struct Edit {
    const char* name;
    std::string text;
    const char* phrase;
  };
  const Edit edits[] = {
      {"nan", nan_point, "POINTS record 1: NaN coordinate"},
      {"index", bad_id, "CONNECTIVITY record 5: vertex index 99 out of range [0, 8)"},
      {"index42", bad_id42, "CELLS record 1: vertex index 99 out of range [0, 8)"},
      {"absurd_points", replaced(v51, "POINTS 8", "POINTS 1000000000000"),
       "line 5: POINTS claims 1000000000000 points but the file has only"},
      {"absurd_cells", replaced(v42, "CELLS 7 34", "CELLS 7 3100000000"),
       "CELLS claims 3100000000 values but the file has only"},
      {"truncated", v51.substr(0, v51.find("CONNECTIVITY") + 60),
       "CONNECTIVITY claims 27 vertex ids but the file has only 34 bytes left"},
      {"wedge",
       replaced(v42, std::string("CELL_TYPES 7\n\0\0\0\x0a\0\0\0\x0a", 21),
                std::string("CELL_TYPES 7\n\0\0\0\x0a\0\0\0\x0d", 21)),
       "CELLS record 1: a wedge needs 6 vertices, this one has 4"},
  };
  for (const auto& e : edits) {
    const std::string path = write(std::string("binedit_") + e.name + ".vtk", e.text);
    EXPECT_CONTAINS(error_of([&] { load_vtk(path); }, path), e.phrase) << e.name;
  }
}

// Any prefix or corruption of a valid file loads or throws InputError:
// never a crash, a read out of bounds or another exception.
TEST(VtkLoader, TruncatedOrCorruptedFilesOnlyEverThrowInputError) {
  std::mt19937 random(12345);
  for (const bool binary : {false, true})
    for (const bool layout51 : {false, true}) {
      const std::string good = cube_vtk(binary, layout51);
      std::vector<std::string> variants;
      for (size_t n = 0; n < good.size(); n += binary ? 1 : 3)
        variants.push_back(good.substr(0, n));
      for (int i = 0; i < 150; ++i) {
        std::string bad = good;
        bad[random() % bad.size()] = char(random() % 256);
        variants.push_back(bad);
      }
      const std::string path = scratch() + "/fuzz.vtk";
      testing::internal::CaptureStderr();  // warnings about the skipped triangle
      for (const auto& text : variants) {
        test::write_file(path, text);
        try {
          const RawMesh raw = load_vtk(path);
          EXPECT_EQ(raw.xyz.size() % 3, 0u);
        } catch (const InputError&) {
        }
      }
      testing::internal::GetCapturedStderr();
    }
}

TEST(OffLoader, TruncatedOrCorruptedFilesOnlyEverThrowInputError) {
  std::mt19937 random(54321);
  const std::string good = cube_off(true), path = scratch() + "/fuzz.off";
  for (size_t n = 0; n < good.size() + 200; ++n) {
    std::string text = good;
    if (n < good.size())
      text.resize(n);
    else
      text[random() % text.size()] = char(random() % 256);
    test::write_file(path, text);
    try {
      load_off(path);
    } catch (const InputError&) {
    }
  }
}

// --- dispatch -----------------------------------------------------------------------------

TEST(LoaderDispatch, PicksTheLoaderByExtension) {
  EXPECT_EQ(load_mesh_file(write("d.off", cube_off(true))).tet_count(), 6u);
  testing::internal::CaptureStderr();
  EXPECT_EQ(load_mesh_file(write("d.VTK", cube_vtk(true, true))).tet_count(), 6u);
  testing::internal::GetCapturedStderr();
  write("d.node", "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n");
  write("d.ele", "1 4 0\n0 0 1 2 3\n");
  EXPECT_EQ(load_mesh_file(scratch() + "/d.node").tet_count(), 1u);
  EXPECT_EQ(load_mesh_file(scratch() + "/d.ele").tet_count(), 1u);
  const std::string msh = write("d.msh", "$MeshFormat\n");
  EXPECT_CONTAINS(error_of([&] { load_mesh_file(msh); }, msh), "unknown mesh format '.msh'");
  const std::string missing = scratch() + "/missing.off";
  EXPECT_CONTAINS(error_of([&] { load_mesh_file(missing); }, missing), "cannot open");
}

// --- files written by real tools (datasets/samples, see make_samples.py) ----------------------

std::string sample(const std::string& name) {
  const char* root = std::getenv("PRAY_SOURCE_DIR");
  const fs::path base =
      root ? fs::path(root) : fs::path(__FILE__).parent_path().parent_path().parent_path();
  return (base / "datasets" / "samples" / name).string();
}

TEST(VtkSamples, FilesWrittenByVtk9AndMeshioLoadAlike) {
  const char* cubes[] = {"vtk9_ascii_51.vtk",  "vtk9_binary_51.vtk",   "vtk9_ascii_42.vtk",
                         "vtk9_binary_42.vtk", "meshio_binary_51.vtk", "meshio_ascii_42.vtk"};
  for (const char* name : cubes) {
    SCOPED_TRACE(name);
    testing::internal::CaptureStderr();  // the vtk9 files hold a triangle, skipped with a warning
    const RawMesh raw = load_vtk(sample(name));
    const RawMesh pressure = load_vtk(sample(name), "pressure");
    testing::internal::GetCapturedStderr();
    EXPECT_EQ(raw.xyz, kCubeXyz);
    EXPECT_EQ(raw.tets, kCubeTets);
    EXPECT_EQ(raw.field, "temperature");
    EXPECT_EQ(raw.scalar, kCubeScalar);
    const TetMesh mesh = build_mesh(raw);
    EXPECT_EQ(mesh.external_faces.size(), 12u);
    EXPECT_EQ(mesh.report.reoriented_tets + mesh.report.degenerate_tets, 0);
    EXPECT_EQ(pressure.scalar, (std::vector<float>{10, 9, 9, 10, 10, 9, 9, 10}));
  }
}

TEST(VtkSamples, HexahedraFromVtk9Build) {
  const RawMesh raw = load_vtk(sample("vtk9_hexes.vtk"));
  EXPECT_EQ(raw.vertex_count(), 12u);
  EXPECT_EQ(raw.tet_count(), 12u);
  EXPECT_EQ(raw.field, "temperature");
  const TetMesh mesh = build_mesh(raw);
  EXPECT_EQ(mesh.external_faces.size(), 20u);
  EXPECT_EQ(mesh.report.reoriented_tets, 0);
}

TEST(TetGenSamples, FilesWrittenByMeshioLoad) {
  const RawMesh raw = load_tetgen(sample("meshio_tetgen.node"));
  EXPECT_EQ(raw.xyz, kCubeXyz);
  EXPECT_EQ(raw.tets, kCubeTets);
  EXPECT_EQ(raw.scalar, kCubeScalar);  // meshio wrote "temperature" as the first attribute
  EXPECT_EQ(build_mesh(raw).external_faces.size(), 12u);
}

// Peak resident memory (KiB) of `pray <args>`, run as a child of its own.
long peak_rss_kb(const std::string& args) {
  const char* bin = std::getenv("PRAY_BINARY");
  if (!bin) return -1;
  const pid_t pid = fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1), ::dup2(null, 2);
    execl("/bin/sh", "sh", "-c", (std::string("exec ") + bin + " " + args).c_str(), nullptr);
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  if (wait4(pid, &status, 0, &usage) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return -1;
  return usage.ru_maxrss;
}

// A .node header's attribute count sized a vector of one string_view per
// field (16 bytes for 2 bytes of file): 4 nodes of 3 million attributes, a
// 24 MB file, took 48 MB more.  The fields past the kept ones are checked,
// not stored.
TEST(TetGenLoader, AttributesAreCheckedNotKept) {
  size_t file_bytes = 0;
  {  // freed before the measurement: a child's peak starts from its parent's pages
    const int nattr = 3000000;
    std::string attrs;
    attrs.reserve(size_t(2 * nattr));
    for (int i = 0; i < nattr; ++i) attrs += "1 ";
    std::string node = "4 3 " + std::to_string(nattr) + " 0\n";
    const char* xyz[4] = {"0 0 0", "1 0 0", "0 1 0", "0 0 1"};
    for (int v = 0; v < 4; ++v) node += std::to_string(v) + " " + xyz[v] + " " + attrs + "\n";
    write("many.node", node);
    file_bytes = node.size();
  }
  write("many.ele", "1 4 0\n0 0 1 2 3\n");
  EXPECT_EQ(load_tetgen(scratch() + "/many.node").scalar, (std::vector<float>{1, 1, 1, 1}));
  // an attribute that is not a number is still found
  write("bad.node", "4 3 2 0\n0 0 0 0 1 1\n1 1 0 0 1 1\n2 0 1 0 1 x\n3 0 0 1 1 1\n");
  write("bad.ele", "1 4 0\n0 0 1 2 3\n");
  EXPECT_NE(error_of([] { load_tetgen(scratch() + "/bad.node"); }, scratch() + "/bad.node")
                .find("line 4: attribute or marker is not a number: 'x'"),
            std::string::npos);
#ifdef PRAY_TEST_SANITIZED
  GTEST_SKIP() << "peak memory under a sanitizer is mostly its shadow memory";
#endif
  const long base = peak_rss_kb("info scene:cube:2");
  const long kb = peak_rss_kb("info " + scratch() + "/many.node");
  if (base < 0 || kb < 0) GTEST_SKIP() << "no pray binary to measure";
  const double file_mb = double(file_bytes) / (1 << 20);
  EXPECT_LT(double(kb - base) / 1024, 1.5 * file_mb) << "peak " << kb << " KiB, base " << base;
}

// ASCII VTK hexahedra grow about 9x while parsed (18 bytes of "8 a b .. h"
// become 6 tetrahedra and their records): the parse checks the memory for
// its cells and their split once the counts are known, before allocating.
TEST(VtkLoader, HexahedraAreSizedBeforeTheyAreSplit) {
  const int n = 30;  // n^3 hexahedra
  std::string text = "# vtk DataFile Version 4.2\nhexes\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  const int p = n + 1;
  text += "POINTS " + std::to_string(p * p * p) + " float\n";
  for (int k = 0; k < p; ++k)
    for (int j = 0; j < p; ++j)
      for (int i = 0; i < p; ++i)
        text += std::to_string(i) + " " + std::to_string(j) + " " + std::to_string(k) + "\n";
  const int cells = n * n * n;
  text += "CELLS " + std::to_string(cells) + " " + std::to_string(9 * cells) + "\n";
  const auto id = [&](int i, int j, int k) { return std::to_string((k * p + j) * p + i); };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        text += "8 " + id(i, j, k) + " " + id(i + 1, j, k) + " " + id(i + 1, j + 1, k) + " " +
                id(i, j + 1, k) + " " + id(i, j, k + 1) + " " + id(i + 1, j, k + 1) + " " +
                id(i + 1, j + 1, k + 1) + " " + id(i, j + 1, k + 1) + "\n";
  text += "CELL_TYPES " + std::to_string(cells) + "\n";
  for (int c = 0; c < cells; ++c) text += "12\n";
  const std::string path = write("hexes.vtk", text);
  EXPECT_EQ(load_mesh_file(path).tet_count(), size_t(6 * cells));
  // Twice the file: enough to read it (1.5x), not to split its cells.
  ASSERT_EQ(setenv("PRAY_MEMORY_LIMIT", std::to_string(2 * text.size()).c_str(), 1), 0);
  const std::string message = error_of([&] { load_mesh_file(path); }, path);
  unsetenv("PRAY_MEMORY_LIMIT");
  EXPECT_NE(message.find(path + ": splitting its cells into tetrahedra needs"), std::string::npos)
      << message;
}

}  // namespace
}  // namespace pray
