// tests/unit/vtu_test.cpp — the VTK XML loader (.vtu, .pvtu): every layout
// VTK writes reads as the legacy file of the same mesh does, files written
// by VTK 9 (datasets/samples), mixed cells split conformingly, cell data,
// the arrays' summaries, and hostile input as one InputError line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "mesh/loaders.h"
#include "mesh/mesh.h"
#include "mesh/vtk_cells.h"
#include "test_support.h"
#include "vtu_fixture.h"

namespace pray {
namespace {

const std::string& scratch() {
  static const std::string dir = test::temp_dir("vtu");
  return dir;
}

std::string write(const std::string& name, const std::string& text) {
  return test::write_file(scratch() + "/" + name, text);
}

std::string sample(const std::string& name) {
  const char* root = std::getenv("PRAY_SOURCE_DIR");
  return std::string(root ? root : ".") + "/datasets/samples/" + name;
}

// The message of the InputError `load` throws (one line, naming `path`).
std::string error_of(const std::function<void()>& load, const std::string& path) {
  try {
    load();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(path + ": ", 0), 0u) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    return m;
  }
  ADD_FAILURE() << "no InputError for " << path;
  return "";
}

RawMesh quiet_load(const std::string& path, const FieldRequest& request = {}) {
  testing::internal::CaptureStderr();
  RawMesh raw = load_mesh_file(path, request);
  testing::internal::GetCapturedStderr();
  return raw;
}

FieldRequest field(const std::string& name, bool cell_to_point = false) {
  FieldRequest r;
  r.name = name;
  r.cell_to_point = cell_to_point;
  return r;
}

// A small grid: the unit cube as 6 tetrahedra, a point and a cell array.
test::VtuGrid cube_grid() {
  test::VtuGrid g;
  g.points = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
  g.connectivity = {0, 1, 2, 6, 0, 2, 3, 6, 0, 3, 7, 6, 0, 7, 4, 6, 0, 4, 5, 6, 0, 5, 1, 6};
  g.offsets = {4, 8, 12, 16, 20, 24};
  g.types = {10, 10, 10, 10, 10, 10};
  g.point_data = {{"s", "Float32", 1, {0, 1, 3, 2, 3, 4, 6, 5}}};
  g.cell_data = {{"material", "Int32", 1, {7, 8, 9, 10, 11, 12}}};
  return g;
}

// Every layout, type and byte order of the writer's: the same RawMesh.
TEST(VtuLoader, EveryLayoutReadsTheSameMesh) {
  const test::VtuGrid g = cube_grid();
  const RawMesh want = load_vtk(write("cube.vtk", test::legacy_vtk_text(g)));
  int n = 0;
  for (const char* format : {"ascii", "binary", "appended"})
    for (const bool zlib : {false, true})
      for (const bool header64 : {false, true})
        for (const bool base64 : {false, true})
          for (const bool big_endian : {false, true}) {
            if (std::string(format) == "ascii" && (zlib || header64 || base64 || big_endian))
              continue;
            if (std::string(format) != "appended" && base64) continue;
            test::VtuLayout l;
            l.format = format, l.zlib = zlib, l.header64 = header64, l.base64 = base64;
            l.big_endian = big_endian;
            test::VtuGrid typed = g;
            typed.points_type = n % 2 ? "Float64" : "Float32";
            typed.ids_type = n % 3 ? "Int64" : "Int32";
            const std::string name = "layout" + std::to_string(n++) + ".vtu";
            SCOPED_TRACE(name + " " + format + (zlib ? " zlib" : "") + (header64 ? " u64" : "") +
                         (base64 ? " base64" : "") + (big_endian ? " BE" : ""));
            const std::string path = write(name, test::vtu_text(typed, l));
            const RawMesh raw = load_vtu(path);
            EXPECT_EQ(raw.xyz, want.xyz);
            EXPECT_EQ(raw.tets, want.tets);
            EXPECT_EQ(raw.scalar, want.scalar);
            EXPECT_EQ(raw.field, "s");
            const RawMesh cells = load_vtu(path, field("material"));
            EXPECT_EQ(cells.cell_scalar, (std::vector<float>{7, 8, 9, 10, 11, 12}));
          }
  EXPECT_EQ(n, 25);
}

// The cube of datasets/samples/vtk9_*.vtk, written by VTK 9 in every layout.
TEST(VtuSamples, FilesWrittenByVtk9ReadAsTheirLegacyTwin) {
  const RawMesh want = quiet_load(sample("vtk9_binary_51.vtk"));
  for (const char* name :
       {"vtk9_ascii.vtu", "vtk9_binary.vtu", "vtk9_binary_zlib.vtu", "vtk9_binary_zlib_u32.vtu",
        "vtk9_appended_raw.vtu", "vtk9_appended_raw_zlib.vtu", "vtk9_appended_raw_zlib_u32.vtu",
        "vtk9_appended_base64.vtu", "vtk9_appended_base64_zlib.vtu", "vtk9_big_endian.vtu"}) {
    SCOPED_TRACE(name);
    testing::internal::CaptureStderr();
    const RawMesh raw = load_vtu(sample(name));
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("skipped 1 cell of lower dimension"), std::string::npos) << err;
    EXPECT_EQ(raw.xyz, want.xyz);
    EXPECT_EQ(raw.tets, want.tets);
    EXPECT_EQ(raw.field, "temperature");
    EXPECT_EQ(raw.scalar, want.scalar);
    EXPECT_EQ(quiet_load(sample(name), field("pressure")).scalar,
              (std::vector<float>{10, 9, 9, 10, 10, 9, 9, 10}));
  }
}

// Wedges, pyramids and a hexahedron (VTK 9): split so that neighbours share
// faces; the .vtk and .vtu VTK wrote of it, and its two-piece .pvtu, agree.
TEST(VtuSamples, MixedCellsSplitConformingly) {
  const RawMesh vtu = quiet_load(sample("vtk9_mixed.vtu"));
  const RawMesh vtk = quiet_load(sample("vtk9_mixed.vtk"));
  EXPECT_EQ(vtu.tet_count(), 2u * 3 + 3u * 2 + 6u);
  EXPECT_EQ(vtu.xyz, vtk.xyz);
  EXPECT_EQ(vtu.tets, vtk.tets);
  EXPECT_EQ(vtu.scalar, vtk.scalar);
  const TetMesh mesh = build_mesh(vtu);
  EXPECT_EQ(mesh.external_faces.size(), 28u);  // the 3 x 1 x 1 box: 14 squares, 2 triangles each
  EXPECT_EQ(mesh.report.reoriented_tets, 0);   // splits come oriented
  const RawMesh pieces = quiet_load(sample("vtk9_pieces.pvtu"));
  EXPECT_EQ(pieces.vertex_count(), 16u);  // shared points merged
  EXPECT_EQ(pieces.tet_count(), vtu.tet_count());
  EXPECT_EQ(build_mesh(pieces).external_faces.size(), 28u);
}

// A .pvtu in shares (cluster mode): the piece files split among 1-4
// readers, the shares assembled in any order, give load_pvtu's mesh bit for
// bit, arrays and the chosen field included; a damaged share is refused.
TEST(VtuSamples, PvtuSharesAssembleIntoTheWholeFile) {
  for (const FieldRequest& request : {FieldRequest{}, field("pressure"), field("pressure", true)}) {
    SCOPED_TRACE(request.name + (request.cell_to_point ? " to points" : ""));
    const std::string path = sample("vtk9_pieces.pvtu");
    testing::internal::CaptureStderr();
    const RawMesh whole = load_pvtu(path, request);
    for (int ranks = 1; ranks <= 4; ++ranks) {
      std::vector<std::vector<uint8_t>> shares;
      for (int r = 0; r < ranks; ++r) shares.push_back(read_pvtu_share(path, request, r, ranks));
      std::reverse(shares.begin(), shares.end());
      const RawMesh raw = assemble_pvtu_shares(path, shares, request);
      EXPECT_EQ(raw.xyz, whole.xyz) << ranks;
      EXPECT_EQ(raw.tets, whole.tets) << ranks;
      EXPECT_EQ(raw.scalar, whole.scalar) << ranks;
      EXPECT_EQ(raw.cell_scalar, whole.cell_scalar) << ranks;
      ASSERT_EQ(raw.arrays.size(), whole.arrays.size()) << ranks;
      for (size_t a = 0; a < raw.arrays.size(); ++a) {
        EXPECT_EQ(raw.arrays[a].name, whole.arrays[a].name);
        EXPECT_EQ(raw.arrays[a].min, whole.arrays[a].min);
      }
    }
    std::vector<uint8_t> share = read_pvtu_share(path, request, 0, 1);
    share.resize(share.size() / 2);
    EXPECT_THROW(assemble_pvtu_shares(path, {share}, request), std::runtime_error);
    testing::internal::GetCapturedStderr();
  }
}

TEST(VtuSamples, CellDataIsConstantPerCellOrAveragedOntoPoints) {
  const RawMesh raw = quiet_load(sample("vtk9_mixed.vtu"), field("pressure"));
  EXPECT_TRUE(raw.scalar.empty());
  // cells 0-1 wedges (3 tets each), 2-4 pyramids (2 each), 5 the hexahedron (6)
  std::vector<float> want;
  const int tets_of[6] = {3, 3, 2, 2, 2, 6};
  for (int c = 0; c < 6; ++c) want.insert(want.end(), size_t(tets_of[c]), float(1.0 + 0.2 * c));
  EXPECT_EQ(raw.cell_scalar, want);
  const TetMesh mesh = build_mesh(raw);
  EXPECT_EQ(mesh.tet_scalar.size(), mesh.tets.size());
  EXPECT_DOUBLE_EQ(mesh.scalar_min, 1.0);
  EXPECT_DOUBLE_EQ(mesh.scalar_max, 2.0);
  // Averaged: point 0 is in cells 0 and 1 only; point 3 in the hexahedron only.
  const RawMesh smooth = quiet_load(sample("vtk9_mixed.vtu"), field("pressure", true));
  EXPECT_TRUE(smooth.cell_scalar.empty());
  EXPECT_FLOAT_EQ(smooth.scalar[0], 1.1f);
  EXPECT_FLOAT_EQ(smooth.scalar[3], 2.0f);
  EXPECT_FLOAT_EQ(smooth.scalar[1], float((1.0 + 1.4 + 1.6 + 1.8) / 4));
}

TEST(VtuSamples, ArraysAreListedWithTheirRanges) {
  FieldRequest r;
  r.list_arrays = true;
  for (const char* name : {"vtk9_mixed.vtu", "vtk9_mixed.vtk", "vtk9_pieces.pvtu"}) {
    SCOPED_TRACE(name);
    const RawMesh raw = quiet_load(sample(name), r);
    ASSERT_EQ(raw.arrays.size(), 3u);
    const auto find = [&](const std::string& n) {
      for (const auto& a : raw.arrays)
        if (a.name == n) return a;
      return ArrayInfo{};
    };
    EXPECT_EQ(find("temperature").association, Association::Point);
    EXPECT_EQ(find("temperature").min, 0);
    EXPECT_EQ(find("temperature").max, 8);
    EXPECT_EQ(find("material").association, Association::Cell);
    EXPECT_EQ(find("material").max, 5);
    EXPECT_EQ(find("pressure").min, 1);
    EXPECT_EQ(find("pressure").max, 2);
  }
}

// Only cell data: its first array is the scalar, said once; no arrays at all:
// said once.
TEST(VtuLoader, AFileWithOnlyCellDataOrNoneSaysSo) {
  test::VtuGrid g = cube_grid();
  g.point_data.clear();
  const std::string cells_only = write("cells_only.vtu", test::vtu_text(g, {}));
  testing::internal::CaptureStderr();
  const RawMesh raw = load_vtu(cells_only);
  std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(raw.field, "material");
  EXPECT_EQ(raw.cell_scalar.size(), 6u);
  EXPECT_NE(err.find("no point data: rendering cell array 'material'"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  g.cell_data.clear();
  const std::string bare = write("bare.vtu", test::vtu_text(g, {}));
  testing::internal::CaptureStderr();
  EXPECT_TRUE(load_vtu(bare).scalar.empty());
  err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("no data arrays: rendering the geometry with a constant scalar"),
            std::string::npos)
      << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(error_of([&] { load_vtu(cells_only, field("nope")); }, cells_only)
                .find("no point- or cell-data array named 'nope' (available: material (cell))"),
            std::string::npos);
}

// --field NAME:magnitude|x|y|z on vector arrays, point and cell data, in
// the ascii and the compressed appended layouts.
TEST(VtuLoader, VectorArraysGiveTheirMagnitudeOrAComponent) {
  test::VtuGrid g = cube_grid();
  std::vector<double> velocity;
  for (int i = 0; i < 8; ++i) velocity.insert(velocity.end(), {double(i), 2.0 * i, 2.0 * i});
  g.point_data.push_back({"velocity", "Float64", 3, velocity});
  g.cell_data.push_back({"flux", "Float32", 2, {3, 4, 6, 8, 9, 12, 12, 16, 15, 20, 18, 24}});
  test::VtuLayout zlib;
  zlib.zlib = true;
  for (const test::VtuLayout& l : {test::VtuLayout{"ascii"}, zlib}) {
    SCOPED_TRACE(l.format);
    const std::string path = write("vectors_" + l.format + ".vtu", test::vtu_text(g, l));
    testing::internal::CaptureStderr();
    const RawMesh speed = load_vtu(path, field("velocity"));
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("rendering its magnitude (velocity:magnitude|x|y|z picks one)"),
              std::string::npos)
        << err;
    EXPECT_EQ(speed.field, "velocity Magnitude");
    EXPECT_EQ(speed.scalar, (std::vector<float>{0, 3, 6, 9, 12, 15, 18, 21}));
    EXPECT_EQ(load_vtu(path, field("velocity:x")).scalar,
              (std::vector<float>{0, 1, 2, 3, 4, 5, 6, 7}));
    EXPECT_EQ(load_vtu(path, field("velocity:2")).field, "velocity Z");
    EXPECT_EQ(load_vtu(path, field("flux:magnitude")).cell_scalar,
              (std::vector<float>{5, 10, 15, 20, 25, 30}));
    EXPECT_EQ(load_vtu(path, field("flux:y")).cell_scalar,
              (std::vector<float>{4, 8, 12, 16, 20, 24}));
    EXPECT_NE(error_of([&] { load_vtu(path, field("flux:z")); }, path)
                  .find("array flux (cell) has 2 components: no component 'z'"),
              std::string::npos);
  }
}

// Found by fuzz_vtu: names repeat or are missing; the scalar is the first
// usable array of the chosen name, not every array of that name in turn (a
// 3-component one overwrote the values, 24 for 8 points).
TEST(VtuLoader, ArraysWithOneNameGiveTheFirstUsableOne) {
  test::VtuGrid g = cube_grid();
  g.point_data = {{"", "Float32", 1, {0, 1, 3, 2, 3, 4, 6, 5}},
                  {"", "Float32", 3, std::vector<double>(24, 7.0)}};
  std::string text = test::vtu_text(g, {});
  for (size_t at; (at = text.find(" Name=\"\"")) != std::string::npos;) text.erase(at, 8);
  const RawMesh raw = quiet_load(write("nameless.vtu", text));
  EXPECT_EQ(raw.scalar, (std::vector<float>{0, 1, 3, 2, 3, 4, 6, 5}));
}

// Quadratic cells keep their corners, with one warning.
TEST(VtuLoader, QuadraticCellsKeepTheirCorners) {
  test::VtuGrid g = cube_grid();
  g.types = {24};  // a quadratic tetrahedron: 4 corners, then 6 mid-edge nodes
  g.connectivity = {0, 1, 3, 4, 2, 5, 6, 7, 0, 0};
  g.offsets = {10};
  g.cell_data = {};
  const std::string path = write("quadratic.vtu", test::vtu_text(g, {}));
  testing::internal::CaptureStderr();
  const RawMesh raw = load_vtu(path);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(raw.tets, (std::vector<int32_t>{0, 1, 3, 4}));
  EXPECT_NE(err.find("1 quadratic or higher-order cell rendered linear"), std::string::npos) << err;
}

// A wedge and a pyramid are cut by the rule of tools/convert.py: the same
// tetrahedra (up to the orientation the split gives them).
TEST(VtkCells, WedgesAndPyramidsSplitAsConvertPyDoes) {
  RawMesh raw;
  raw.xyz.assign(3 * 8, 0.0f);
  for (int i = 0; i < 8; ++i)
    raw.xyz[3 * size_t(i)] = float(i), raw.xyz[3 * size_t(i) + 1] = float(i * i % 5),
                raw.xyz[3 * size_t(i) + 2] = float(i % 3);
  CellSplitter split(raw);
  const int32_t pyramid[5] = {3, 1, 2, 5, 0};  // smallest base id 1 at local 1: diagonal 1-3
  EXPECT_EQ(split.add(*find_vtk_cell_type(14), pyramid, 5, 0, -1), "");
  const int32_t wedge[6] = {4, 6, 2, 7, 1, 5};  // smallest id 1 at local 4 (top triangle)
  EXPECT_EQ(split.add(*find_vtk_cell_type(13), wedge, 6, 1, -1), "");
  // convert.py: pyramid p = argmin(base) % 2 = 1 -> [1,2,3,4], [1,3,0,4] in local ids;
  // wedge: w = [c4, c5, c3, c1, c2, c0] = [1, 5, 7, 6, 2, 4], t1 = w[0,4,5,3] = [1, 2, 4, 6],
  // diag15: min(5, 4) < min(7, 2) is false -> [1, 5, 7, 2] and [1, 7, 4, 2].
  const std::vector<std::vector<int32_t>> want = {
      {1, 2, 5, 0}, {1, 5, 3, 0}, {1, 2, 4, 6}, {1, 5, 7, 2}, {1, 7, 4, 2}};
  ASSERT_EQ(raw.tet_count(), want.size());
  for (size_t t = 0; t < want.size(); ++t) {
    std::vector<int32_t> got(raw.tets.begin() + std::ptrdiff_t(4 * t),
                             raw.tets.begin() + std::ptrdiff_t(4 * t + 4));
    std::vector<int32_t> w = want[t];
    std::sort(got.begin(), got.end());
    std::sort(w.begin(), w.end());
    EXPECT_EQ(got, w) << "tet " << t;
  }
  EXPECT_EQ(split.tet_cell(), (std::vector<int64_t>{0, 0, 1, 1, 1}));
}

// Boxes of wedges, pyramids and mixed cells: conforming (boundary faces are
// exactly those of the box, no face shared by three cells), in .vtk and .vtu.
TEST(VtkCells, BoxesOfMixedCellsAreConforming) {
  const int n = 3;
  for (const auto kind : {test::BoxCells::Hexahedra, test::BoxCells::Wedges,
                          test::BoxCells::Pyramids, test::BoxCells::Mixed}) {
    SCOPED_TRACE(int(kind));
    const test::VtuGrid g = test::box_grid(n, kind);
    test::VtuLayout l;
    l.zlib = true;
    const RawMesh vtu = load_vtu(write("box.vtu", test::vtu_text(g, l)));
    const RawMesh vtk = load_vtk(write("box.vtk", test::legacy_vtk_text(g)));
    EXPECT_EQ(vtu.tets, vtk.tets);
    const TetMesh mesh = build_mesh(vtu);
    EXPECT_EQ(mesh.external_faces.size(), size_t(6 * n * n * 2));
    EXPECT_EQ(mesh.report.non_manifold_faces, 0);
    EXPECT_EQ(mesh.report.reoriented_tets, 0);
  }
}

struct BadCase {
  const char* name;
  std::string text;
  const char* phrase;
};

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

TEST(VtuLoader, RejectsHostileInputWithOneLine) {
  const test::VtuGrid g = cube_grid();
  test::VtuLayout raw, zlib, ascii, b64;
  zlib.zlib = true;
  zlib.block_size = 16;
  ascii.format = "ascii";
  b64.format = "binary";
  const std::string a = test::vtu_text(g, ascii), r = test::vtu_text(g, raw),
                    z = test::vtu_text(g, zlib), b = test::vtu_text(g, b64);
  // The appended block of z, and where its Points array's header starts.
  const size_t blob = z.find('_', z.find("<AppendedData")) + 1;
  const std::string points_offset = [&] {
    const size_t at = z.find("Name=\"Points\"");
    const size_t o = z.find("offset=\"", at) + 8;
    return z.substr(o, z.find('"', o) - o);
  }();
  const size_t points_header = blob + std::stoul(points_offset);
  const auto patched = [&](size_t at, const std::string& bytes) {
    std::string t = z;
    return t.replace(at, bytes.size(), bytes);
  };
  const std::string u64_huge("\xff\xff\xff\xff\xff\xff\xff\x7f", 8);
  // 4000 zero points in one zlib block, its compressed size then set to 1
  // byte: more than deflate can expand (refused before the output exists).
  std::string ratio = [&] {
    test::VtuGrid big = g;
    big.points.resize(3 * 4000, 0.0);
    big.point_data[0].values.resize(4000, 0.0);
    test::VtuLayout l;
    l.zlib = true;
    l.block_size = 1 << 16;
    std::string t = test::vtu_text(big, l);
    const size_t at = t.find('_', t.find("<AppendedData")) + 1 + 24;  // "s": its block's size
    return t.replace(at, 8, std::string("\x01\0\0\0\0\0\0\0", 8));
  }();
  const BadCase cases[] = {
      {"empty", "", "XML: no element found"},
      {"not_xml", "hello", "XML: syntax error"},
      {"truncated_xml", a.substr(0, a.size() / 2), "XML: "},
      {"doctype", "<?xml version=\"1.0\"?><!DOCTYPE x [<!ENTITY a \"aaaa\">]><VTKFile/>",
       "a document type declaration (DTD) is not allowed"},
      {"polydata", replaced(a, "type=\"UnstructuredGrid\"", "type=\"PolyData\""),
       "VTKFile type 'PolyData' is not read"},
      {"no_piece", "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid/></VTKFile>",
       "no Piece element"},
      {"negative_points", replaced(a, "NumberOfPoints=\"8\"", "NumberOfPoints=\"-1\""),
       "NumberOfPoints >= 0"},
      {"giant_points", replaced(a, "NumberOfPoints=\"8\"", "NumberOfPoints=\"1000000000000\""),
       "too many points for 32-bit ids"},
      {"giant_cells_ascii", replaced(a, "NumberOfCells=\"6\"", "NumberOfCells=\"1000000000\""),
       "claims 1000000000 values but its text has only"},
      {"giant_cells_raw", replaced(r, "NumberOfCells=\"6\"", "NumberOfCells=\"100000000\""),
       "the piece's counts need 800000000"},
      {"lz4", replaced(z, "vtkZLibDataCompressor", "vtkLZ4DataCompressor"),
       "compressor 'vtkLZ4DataCompressor' is not read"},
      {"header16", replaced(a, "header_type=\"UInt64\"", "header_type=\"UInt16\""),
       "header_type 'UInt16' is neither UInt32 nor UInt64"},
      {"nan_point", replaced(a, "\n0 0 0 1 0 0", "\nnan 0 0 1 0 0"), "NaN coordinate"},
      {"inf_point", replaced(a, "\n0 0 0 1 0 0", "\n1e39 0 0 1 0 0"), "out of float range"},
      {"nan_scalar", replaced(a, "\n0 1 3 2", "\n0 nan 3 2"), "NaN scalar"},
      {"word_in_ids", replaced(a, "\n0 1 2 6 0", "\n0 one 2 6 0"),
       "value is not an integer: 'one'"},
      {"id_out_of_range", replaced(a, "\n0 1 2 6 0", "\n0 1 2 99 0"),
       "vertex index 99 out of range [0, 8)"},
      {"negative_id", replaced(a, "\n0 1 2 6 0", "\n0 1 2 -1 0"), "vertex index -1 out of range"},
      {"offsets_decrease", replaced(a, "\n4 8 12", "\n4 3 12"), "offsets must not decrease"},
      {"unknown_type", replaced(a, "\n10 10 10", "\n10 200 10"), "unknown VTK cell type 200"},
      {"polyhedron", replaced(a, "\n10 10 10", "\n10 42 10"),
       "VTK type 42 (polyhedron) is not read"},
      {"wedge_of_4", replaced(a, "\n10 10 10", "\n10 13 10"),
       "a wedge needs 6 vertices, this one has 4"},
      {"too_many_values", replaced(a, "\n0 1 3 2", "\n0 1 3 2 7"),
       "more values than the 8 the piece's counts need"},
      {"points_2d",
       replaced(a, "Name=\"Points\" NumberOfComponents=\"3\"",
                "Name=\"Points\" NumberOfComponents=\"2\""),
       "Points must have 3 components"},
      {"no_connectivity", replaced(a, "Name=\"connectivity\"", "Name=\"conn\""),
       "Cells has no DataArray named 'connectivity'"},
      {"float_ids",
       replaced(a, "type=\"Int64\" Name=\"connectivity\"",
                "type=\"Float32\" Name=\"connectivity\""),
       "connectivity must have an integer type"},
      {"string_type",
       replaced(a, "type=\"Float32\" Name=\"Points\"", "type=\"String\" Name=\"Points\""),
       "type 'String' holds no numbers"},
      {"bad_format", replaced(a, "format=\"ascii\"", "format=\"hex\""),
       "format 'hex' is not ascii, binary or appended"},
      {"byte_count",
       replaced(r, std::string("\x20\0\0\0\0\0\0\0", 8), std::string("\x21\0\0\0\0\0\0\0", 8)),
       "its header says 33 bytes, the piece's counts need 32"},
      {"truncated_raw", r.substr(0, r.find('_', r.find("<AppendedData")) + 1 + 72 + 20),
       "claims 96 bytes but the file has only 12 left"},
      {"truncated_header", r.substr(0, r.find('_', r.find("<AppendedData")) + 1 + 72 + 4),
       "truncated: no byte count (truncated: the appended data ends after 4 of 8 bytes)"},
      {"offset_past_end", replaced(r, "offset=\"0\"", "offset=\"999999\""),
       "offset 999999 is past the end of the appended data"},
      {"no_underscore", replaced(r, "   _", "    "), "AppendedData does not start with '_'"},
      {"bad_encoding", replaced(r, "encoding=\"raw\"", "encoding=\"hex\""),
       "AppendedData encoding must be raw or base64"},
      {"no_appended", r.substr(0, r.find("<AppendedData")) + "</VTKFile>\n",
       "format is appended but the file has no AppendedData"},
      {"bad_base64", replaced(b, "AAAA", "AA!A"), "is not base64"},
      {"blocks_huge", patched(points_header, u64_huge), "compressed blocks but the file has only"},
      {"block_ratio", ratio, "block 0 claims 16000 bytes from 1 compressed ones"},
      {"corrupt_block", patched(points_header + 8 * (3 + 6) + 2, "\x55\x55\x55\x55"),
       "compressed block 0: "},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = write(std::string("bad_") + c.name + ".vtu", c.text);
    const std::string m = error_of([&] { load_vtu(path); }, path);
    EXPECT_NE(m.find(c.phrase), std::string::npos) << m;
  }
}

TEST(VtuLoader, PvtuPiecesMustBeVtuFilesThatExist) {
  const std::string head = "<VTKFile type=\"PUnstructuredGrid\"><PUnstructuredGrid>";
  const std::string missing =
      write("missing.pvtu", head + "<Piece Source=\"nowhere.vtu\"/></PUnstructuredGrid></VTKFile>");
  EXPECT_NE(error_of([&] { load_pvtu(missing); }, scratch() + "/nowhere.vtu").find("cannot open"),
            std::string::npos);
  const std::string other =
      write("other.pvtu", head + "<Piece Source=\"a.pvtu\"/></PUnstructuredGrid></VTKFile>");
  EXPECT_NE(error_of([&] { load_pvtu(other); }, other).find("is not a .vtu file"),
            std::string::npos);
  const std::string empty = write("empty.pvtu", head + "</PUnstructuredGrid></VTKFile>");
  EXPECT_NE(error_of([&] { load_pvtu(empty); }, empty).find("no Piece element"), std::string::npos);
}

}  // namespace
}  // namespace pray
