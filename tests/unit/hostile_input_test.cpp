// tests/unit/hostile_input_test.cpp — files from strangers, through the pray
// binary: giant and negative counts, counts that overflow when
// multiplied, 0-byte files, files that end mid-record, NaN/Inf in every
// numeric field, indices at and past INT32_MAX, faces shared by 3 tets,
// absurd transfer functions and image headers, devices and FIFOs given as
// files.  Each must give exit code 2 and one stderr line naming the file,
// within a time bound: never a crash (exit
// >= 128), a hang or a partial output.  tests/unit/loaders_test.cpp checks
// the loaders' messages in detail; this file checks the whole program.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "mesh/loaders.h"
#include "mesh/mesh.h"
#include "test_support.h"
#include "vtu_fixture.h"

namespace pray {
namespace {

namespace fs = std::filesystem;

// Seconds one run may take before it counts as a hang.
constexpr int kRunLimitSeconds = 60;

const std::string& dir() {
  static const std::string d = test::temp_dir("hostile");
  return d;
}

std::string put(const std::string& name, const std::string& bytes) {
  return test::write_file(dir() + "/" + name, bytes);
}

// The pray binary under a wall-clock bound (coreutils timeout: exit 124, or
// 137 after the kill), so that a hang fails the test instead of the suite;
// `limits` is shell run first (ulimit -v N).  Its output goes to `out`.
std::string bounded_command(const std::string& args, const std::string& env, const std::string& out,
                            const std::string& limits = "") {
  const char* bin = std::getenv("PRAY_BINARY");
  const std::string exe =
      bin ? bin
          : (fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "pray").string();
  const std::string run = (env.empty() ? "" : "env " + env + " ") + "timeout -k 5 " +
                          std::to_string(kRunLimitSeconds) + " " + exe + " " + args;
  const std::string command = limits.empty() ? run : "bash -c \"" + limits + "; exec " + run + "\"";
  return command + " >" + out + "/out 2>" + out + "/err";
}

test::RunResult result_of(int status, const std::string& out) {
  test::RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = test::read_file(out + "/out");
  r.err = test::read_file(out + "/err");
  return r;
}

// test::run_pray under the time bound.
test::RunResult run_bounded(const std::string& args, const std::string& env = "",
                            const std::string& limits = "") {
  const std::string out = test::temp_dir("run");
  return result_of(std::system(bounded_command(args, env, out, limits).c_str()), out);
}

// run_bounded, and the largest resident set of the processes it ran (KiB):
// the command runs in a child of a fork, whose RUSAGE_CHILDREN is theirs
// alone.
struct Measured {
  test::RunResult run;
  long peak_kib = 0;
};
Measured run_measured(const std::string& args, const std::string& env = "") {
  const std::string out = test::temp_dir("run");
  const std::string command = bounded_command(args, env, out);
  int fds[2];
  if (::pipe(fds) != 0) return {};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    long v[2] = {std::system(command.c_str()), 0};
    rusage u{};
    ::getrusage(RUSAGE_CHILDREN, &u);
    v[1] = u.ru_maxrss;
    (void)!::write(fds[1], v, sizeof v);
    _exit(0);
  }
  ::close(fds[1]);
  long v[2] = {-1, 0};
  const bool got = ::read(fds[0], v, sizeof v) == ssize_t(sizeof v);
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  Measured m;
  m.run = result_of(got ? int(v[0]) : -1, out);
  m.peak_kib = v[1];
  return m;
}

int lines(const std::string& s) {
  int n = 0;
  for (const char c : s) n += c == '\n';
  return n;
}

bool has_control_bytes(const std::string& s) {
  for (size_t i = 0; i + 1 < s.size(); ++i)  // the final newline is the line's end
    if (static_cast<unsigned char>(s[i]) < 0x20 || s[i] == 0x7f) return true;
  return false;
}

// With PRAY_HOSTILE_REPORT=<file>, each case appends a Markdown table row
// (test, input, exit code, the error line): docs/reliability.md's table.
void report_row(const std::string& path, const test::RunResult& r) {
  const char* report = std::getenv("PRAY_HOSTILE_REPORT");
  if (!report) return;
  const auto* info = testing::UnitTest::GetInstance()->current_test_info();
  std::string line = r.err.substr(0, r.err.find('\n'));
  for (size_t at; (at = line.find(dir() + "/")) != std::string::npos;)
    line.replace(at, dir().size() + 1, "");
  for (size_t at; (at = line.find('|')) != std::string::npos;) line.replace(at, 1, "\\|");
  const std::string name = path.rfind(dir() + "/", 0) == 0 ? path.substr(dir().size() + 1) : path;
  std::ofstream(report, std::ios::app) << "| " << info->test_suite_name() << " | `" << name
                                       << "` | " << r.exit_code << " | " << line << " |\n";
}

// A bad input: exit 2 (`codes` lists others allowed), one line of printable
// text naming `path` and containing `phrase`.
void expect_refused(const std::string& args, const std::string& path, const std::string& phrase,
                    std::vector<int> codes = {2}, const std::string& env = "",
                    const std::string& limits = "") {
  const test::RunResult r = run_bounded(args, env, limits);
  report_row(path, r);
  SCOPED_TRACE(args);
  EXPECT_LT(r.exit_code, 124) << "crash or hang: " << r.err;
  EXPECT_NE(std::find(codes.begin(), codes.end(), r.exit_code), codes.end()) << r.err;
  // an empty phrase matches any line, and a test that cannot fail
  EXPECT_FALSE(phrase.empty()) << "every case names the problem it expects";
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_FALSE(has_control_bytes(r.err)) << r.err;
  EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(phrase), std::string::npos) << "expected '" << phrase << "' in: " << r.err;
}

std::string out_png() {
  return dir() + "/never.png";
}

std::string render_mesh(const std::string& mesh) {
  return "render --mesh " + mesh + " --backend cpu --size 8 --quiet --out " + out_png();
}

struct Case {
  std::string name;  // also the file name, with its extension
  std::string text;
  std::string phrase;
};

// Every case refused by `pray render`, and nothing written.
void expect_meshes_refused(const std::vector<Case>& cases) {
  for (const auto& c : cases) {
    const std::string path = put(c.name, c.text);
    expect_refused(render_mesh(path), path, c.phrase);
    EXPECT_FALSE(fs::exists(out_png())) << c.name;
  }
}

// Comment lines that keep the loaders' claim check (2 bytes per number
// left) from firing before the problem a tiny case is about.
const std::string kPad = "# " + std::string(120, '-') + "\n";

// --- .off ---------------------------------------------------------------------------------

const std::string kOffVertices = "0 0 0 0\n1 0 0 1\n0 1 0 2\n0 0 1 3\n";

// A one-tet .off with field `i` (0..15: x y z s of 4 vertices) replaced.
std::string off_with_vertex_field(int i, const std::string& value) {
  std::string v[16] = {"0", "0", "0", "0", "1", "0", "0", "1",
                       "0", "1", "0", "2", "0", "0", "1", "3"};
  v[i] = value;
  std::string text = "4 1\n" + kPad;
  for (int k = 0; k < 16; ++k) text += v[k] + (k % 4 == 3 ? "\n" : " ");
  return text + "0 1 2 3\n";
}

TEST(HostileOff, GiantNegativeAndOverflowingCounts) {
  expect_meshes_refused({
      {"giant.off", "1000000000000 1\n0 0 0\n", "header claims 1000000000000 vertices"},
      // x 16 bytes per tetrahedron overflows 32 bits; x 4 or 8 overflows 64 bits.
      {"tets_2e30.off", "4 1073741824\n" + kOffVertices, "header claims 1073741824 tetrahedra"},
      {"verts_2e62.off", "4611686018427387904 1\n", "header claims 4611686018427387904 vertices"},
      {"verts_2e61.off", "2305843009213693952 1\n", "header claims 2305843009213693952 vertices"},
      {"int64_max.off", "4 9223372036854775807\n" + kOffVertices,
       "header claims 9223372036854775807 tetrahedra"},
      {"past_int64.off", "9223372036854775808 1\n", "vertex count is not an integer"},
      {"neg_verts.off", "-1 1\n", "vertex count is negative: -1"},
      {"neg_tets.off", "4 -1\n", "tetrahedron count is negative: -1"},
      {"nan_count.off", "nan 1\n", "vertex count is not an integer: 'nan'"},
  });
}

TEST(HostileOff, EmptyAndCutMidRecord) {
  expect_meshes_refused({
      {"zero_bytes.off", "", "empty file"},
      {"cut_vertex.off", "4 1\n" + kPad + "0 0 0\n1 0 0\n0 1 0\n0 0",
       "expected a vertex 'x y z [s]', found 2 fields"},
      {"cut_tet.off", "4 1\n" + kPad + "0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 1 2",
       "expected a tetrahedron 'a b c d', found 3 fields"},
      {"cut_number.off", "4 1\n" + kPad + "0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 1 2 3e",
       "vertex index is not an integer: '3e'"},
  });
}

TEST(HostileOff, NanAndInfInEveryField) {
  for (int field = 0; field < 16; ++field)
    for (const std::string value : {"nan", "-inf", "1e39"}) {
      const std::string what = field % 4 == 3 ? "scalar" : "coordinate";
      const std::string phrase = value == "nan"    ? "NaN " + what
                                 : value == "-inf" ? "infinite " + what
                                                   : what + " 1e+39 is out of float range";
      const std::string path = put("field" + std::to_string(field) + value + ".off",
                                   off_with_vertex_field(field, value));
      // Line 1 is the header, line 2 the padding comment.
      expect_refused(render_mesh(path), path,
                     "line " + std::to_string(3 + field / 4) + ": " + phrase);
    }
  // A NaN where an integer belongs.
  expect_meshes_refused({{"nan_index.off", "4 1\n" + kPad + kOffVertices + "0 1 nan 3\n",
                          "vertex index is not an integer: 'nan'"}});
}

TEST(HostileOff, IndicesAtAndPastInt32Max) {
  const std::string head = "4 1\n" + kPad + kOffVertices;
  expect_meshes_refused({
      {"imax.off", head + "0 1 2 2147483647\n", "vertex index 2147483647 out of range [0, 4)"},
      {"imax1.off", head + "0 1 2 2147483648\n", "vertex index 2147483648 out of range [0, 4)"},
      {"imin1.off", head + "0 1 -2147483649 3\n", "vertex index -2147483649 out of range [0, 4)"},
      {"i64.off", head + "0 1 2 99999999999999999999\n", "vertex index is not an integer"},
  });
}

// --- VTK legacy -----------------------------------------------------------------------------

// A one-tet (or three-tet) UNSTRUCTURED_GRID, ASCII or big-endian BINARY.
struct VtkParts {
  std::vector<float> xyz = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::vector<int32_t> cells = {4, 0, 1, 2, 3};  // 4.2 layout: count, ids...
  std::vector<int32_t> types = {10};
  std::vector<float> scalar = {0, 1, 2, 3};
  std::string points_count, cells_header, types_count;  // overrides ("" = the real ones)
};

template <class T>
std::string values(bool binary, const std::vector<T>& v) {
  std::string out;
  for (const T x : v) {
    if (binary) {
      uint32_t bits = 0;
      std::memcpy(&bits, &x, 4);
      for (int s = 24; s >= 0; s -= 8) out.push_back(char((bits >> s) & 0xff));
    } else {
      char text[32];
      if constexpr (std::is_floating_point_v<T>)
        std::snprintf(text, sizeof text, "%.9g ", double(x));
      else
        std::snprintf(text, sizeof text, "%d ", int(x));
      out += text;
    }
  }
  return out + "\n";
}

std::string vtk_file(bool binary, const VtkParts& p = {}) {
  const size_t npoints = p.xyz.size() / 3;
  std::string t = "# vtk DataFile Version 4.2\nhostile\n" +
                  std::string(binary ? "BINARY" : "ASCII") + "\nDATASET UNSTRUCTURED_GRID\n";
  t += "POINTS " + (p.points_count.empty() ? std::to_string(npoints) : p.points_count) +
       " float\n" + values(binary, p.xyz);
  t += "CELLS " +
       (p.cells_header.empty()
            ? std::to_string(p.types.size()) + " " + std::to_string(p.cells.size())
            : p.cells_header) +
       "\n" + values(binary, p.cells);
  t += "CELL_TYPES " + (p.types_count.empty() ? std::to_string(p.types.size()) : p.types_count) +
       "\n" + values(binary, p.types);
  t += "POINT_DATA " + std::to_string(npoints) + "\nSCALARS s float 1\nLOOKUP_TABLE default\n" +
       values(binary, p.scalar);
  return t;
}

const std::string kVtkHeader =
    "# vtk DataFile Version 4.2\nhostile\nASCII\nDATASET UNSTRUCTURED_GRID\n";

TEST(HostileVtk, GiantNegativeAndOverflowingCounts) {
  for (const bool binary : {false, true}) {
    const std::string b = binary ? "_bin" : "";
    const auto with = [&](auto edit) {
      VtkParts p;
      edit(p);
      return vtk_file(binary, p);
    };
    expect_meshes_refused({
        {"points_1e12" + b + ".vtk", with([](VtkParts& p) { p.points_count = "1000000000000"; }),
         "POINTS claims 1000000000000 points"},
        {"points_2e62" + b + ".vtk",
         with([](VtkParts& p) { p.points_count = "4611686018427387904"; }),
         "POINTS claims 4611686018427387904 points"},
        // 2^30 cells of 5 values: x 4 bytes overflows 32 bits.
        {"cells_2e30" + b + ".vtk",
         with([](VtkParts& p) { p.cells_header = "1073741824 5368709120"; }),
         "CELLS claims 5368709120 values"},
        {"cells_2e62" + b + ".vtk",
         with([](VtkParts& p) { p.cells_header = "1 4611686018427387904"; }),
         "CELLS claims 4611686018427387904 values"},
        {"neg_points" + b + ".vtk", with([](VtkParts& p) { p.points_count = "-1"; }),
         "point count is negative: -1"},
        {"neg_cells" + b + ".vtk", with([](VtkParts& p) { p.cells_header = "-1 5"; }),
         "cell count is negative: -1"},
        {"neg_types" + b + ".vtk", with([](VtkParts& p) { p.types_count = "-1"; }),
         "cell count is negative: -1"},
        {"neg_cell_size" + b + ".vtk", with([](VtkParts& p) {
           p.cells = {-1, 0, 1, 2, 3};
         }),
         "cell 0 claims -1 vertices"},
    });
  }
  // The 5.1 layout, attributes and FIELD arrays (ASCII: the counts are text either way).
  const std::string geometry = kVtkHeader + "POINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\n";
  const std::string cells =
      "CELLS 2 4\nOFFSETS vtktypeint64\n0 4\nCONNECTIVITY vtktypeint64\n"
      "0 1 2 3\nCELL_TYPES 1\n10\n";
  expect_meshes_refused({
      {"offsets_2e62.vtk",
       geometry + "CELLS 4611686018427387904 4\nOFFSETS vtktypeint64\n0 4\n" + kPad,
       "OFFSETS claims 4611686018427387904 offsets"},
      {"connectivity_2e61.vtk",
       geometry + "CELLS 2 2305843009213693952\nOFFSETS vtktypeint64\n0 4\n" + kPad,
       "does not match the connectivity size 2305843009213693952"},
      {"components_2e62.vtk",
       geometry + cells + "POINT_DATA 4\nSCALARS v float 4611686018427387904\n0 1 2 3\n",
       "claims 4611686018427387904 components"},
      {"point_data_1e12.vtk", geometry + cells + "POINT_DATA 1000000000000\n",
       "POINT_DATA has 1000000000000 tuples but POINTS has 4 points"},
      {"lut_2e61.vtk",
       geometry + cells + "POINT_DATA 4\nLOOKUP_TABLE t 2305843009213693952\n0 0 0 0\n",
       "claims 2305843009213693952 tuples"},
      {"field_1e12.vtk", geometry + cells + "POINT_DATA 4\nFIELD f 1000000000000\n",
       "truncated: expected 1000000000000 FIELD arrays, found 0"},
      {"field_tuples_2e62.vtk",
       geometry + cells + "POINT_DATA 4\nFIELD f 1\np 1 4611686018427387904 float\n0 1\n",
       "array p has 4611686018427387904 tuples but POINT_DATA has 4"},
  });
}

TEST(HostileVtk, EmptyAndCutMidRecord) {
  const std::string ascii = vtk_file(false), binary = vtk_file(true);
  const size_t points = binary.find("POINTS 4 float\n") + 15;
  const size_t cells = binary.find("CELLS 1 5\n") + 10;
  expect_meshes_refused({
      {"zero_bytes.vtk", "", "empty file"},
      {"cut_header.vtk", "# vtk DataFile Version 4.2\nhostile\nASC", "expected ASCII or BINARY"},
      {"cut_points.vtk", ascii.substr(0, ascii.find("0 1 0 0 0 1")) + std::string(40, '\n'),
       "truncated: unexpected end of file in POINTS"},
      {"cut_cells.vtk", ascii.substr(0, ascii.find("4 0 1 2 3") + 5) + std::string(40, '\n'),
       "truncated: unexpected end of file in CELLS"},
      // Binary: 6 of the 12 coordinates; 3 of the 5 cell values.
      {"cut_points_bin.vtk", binary.substr(0, points + 24),
       "POINTS claims 4 points but the file has only 24 bytes left"},
      {"cut_cells_bin.vtk", binary.substr(0, cells + 12),
       "CELLS claims 5 values but the file has only 12 bytes left"},
  });
}

TEST(HostileVtk, NanAndInfInEveryArray) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (const bool binary : {false, true})
    for (size_t i = 0; i < 12; ++i) {
      VtkParts p;
      p.xyz[i] = i % 2 ? -inf : nan;
      const std::string path =
          put("xyz" + std::to_string(i) + (binary ? "_bin" : "") + ".vtk", vtk_file(binary, p));
      const std::string phrase = i % 2 ? "infinite coordinate" : "NaN coordinate";
      expect_refused(render_mesh(path), path,
                     binary ? "POINTS record " + std::to_string(i / 3) + ": " + phrase : phrase);
    }
  for (const bool binary : {false, true})
    for (size_t i = 0; i < 4; ++i) {
      VtkParts p;
      p.scalar[i] = i % 2 ? inf : nan;
      const std::string path =
          put("scalar" + std::to_string(i) + (binary ? "_bin" : "") + ".vtk", vtk_file(binary, p));
      expect_refused(render_mesh(path), path, i % 2 ? "infinite scalar" : "NaN scalar");
    }
  // A FIELD array that becomes the scalar; NaN where a count or an index belongs.
  const std::string geometry = kVtkHeader +
                               "POINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\n"
                               "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n";
  expect_meshes_refused({
      {"field_nan.vtk", geometry + "POINT_DATA 4\nFIELD f 1\np 1 4 double\n0 nan 1 2\n",
       "NaN scalar"},
      {"nan_count.vtk", kVtkHeader + "POINTS nan float\n", "point count is not an integer: 'nan'"},
      {"nan_index.vtk",
       kVtkHeader + "POINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\nCELLS 1 5\n4 0 1 nan 3\n" + kPad,
       "vertex index is not an integer: 'nan'"},
  });
}

TEST(HostileVtk, IndicesAtAndPastInt32Max) {
  for (const bool binary : {false, true})
    for (const int32_t id :
         {std::numeric_limits<int32_t>::max(), 4, -1, std::numeric_limits<int32_t>::min()}) {
      VtkParts p;
      p.cells = {4, 0, 1, id, 3};
      const std::string path =
          put("id" + std::to_string(id) + (binary ? "_bin" : "") + ".vtk", vtk_file(binary, p));
      expect_refused(render_mesh(path), path,
                     "vertex index " + std::to_string(id) + " out of range [0, 4)");
    }
  // 64-bit ids in the 5.1 layout.
  expect_meshes_refused({{"id_2e40.vtk",
                          kVtkHeader + "POINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\nCELLS 2 4\n"
                                       "OFFSETS vtktypeint64\n0 4\nCONNECTIVITY vtktypeint64\n"
                                       "0 1 2 1099511627776\nCELL_TYPES 1\n10\n",
                          "vertex index 1099511627776 out of range"}});
}

// Three tetrahedra on the face (0, 1, 2).
const std::vector<float> kThreeOnAFaceXyz = {0, 0, 0, 1, 0, 0,  0,    1,    0,
                                             0, 0, 1, 0, 0, -1, 0.2f, 0.2f, 2};
const std::vector<int32_t> kThreeOnAFaceTets = {0, 1, 2, 3, 0, 2, 1, 4, 0, 1, 2, 5};

TEST(HostileVtk, FaceSharedByThreeTets) {
  for (const bool binary : {false, true}) {
    VtkParts p;
    p.xyz = kThreeOnAFaceXyz;
    p.cells.clear();
    for (size_t t = 0; t < 3; ++t) {
      p.cells.push_back(4);
      p.cells.insert(p.cells.end(), &kThreeOnAFaceTets[4 * t], &kThreeOnAFaceTets[4 * t + 4]);
    }
    p.types = {10, 10, 10};
    p.scalar.assign(6, 1.0f);
    const std::string path =
        put(std::string("three") + (binary ? "_bin" : "") + ".vtk", vtk_file(binary, p));
    expect_refused(render_mesh(path), path, "a face is shared by more than two cells");
  }
}

// --- TetGen ---------------------------------------------------------------------------------

const char* kGoodNode = "4 3 1 0\n0 0 0 0 5\n1 1 0 0 6\n2 0 1 0 7\n3 0 0 1 8\n";
const char* kGoodEle = "1 4 0\n0 0 1 2 3\n";

// Writes <name>.node and <name>.ele; `bad` names the file the error must name.
void expect_tetgen_refused(const std::string& name, const std::string& node, const std::string& ele,
                           const char* bad, const std::string& phrase) {
  const std::string stem = dir() + "/" + name;
  test::write_file(stem + ".node", node);
  test::write_file(stem + ".ele", ele);
  expect_refused(render_mesh(stem + ".node"), stem + "." + bad, phrase);
  EXPECT_FALSE(fs::exists(out_png())) << name;
}

TEST(HostileTetGen, CountsEmptyFilesAndCutRecords) {
  const std::string pad_node = std::string(kGoodNode) + kPad, pad_ele = kGoodEle + kPad;
  struct T {
    const char* name;
    std::string node, ele;
    const char* bad;
    const char* phrase;
  };
  const T cases[] = {
      {"giant_nodes", "1000000000000 3 0 0\n0 0 0 0\n", kGoodEle, "node",
       "header claims 1000000000000 nodes"},
      {"attributes_2e62", "4 3 4611686018427387904 0\n", kGoodEle, "node",
       "header claims 4611686018427387904 attributes per node"},
      {"nodes_2e30", "1073741824 3 1 0\n0 0 0 0 1\n", kGoodEle, "node",
       "header claims 1073741824 nodes"},
      {"giant_tets", pad_node, "1000000000000 4 0\n", "ele",
       "header claims 1000000000000 tetrahedra"},
      {"ele_attributes_2e62", pad_node, "1 4 4611686018427387904\n", "ele",
       "header claims 4611686018427387904 attributes per tetrahedron"},
      {"neg_nodes", "-1 3 0 0\n", kGoodEle, "node", "header count is negative: -1"},
      {"neg_tets", pad_node, "-5 4 0\n", "ele", "header count is negative: -5"},
      {"zero_node", "", kGoodEle, "node", "empty file"},
      {"zero_ele", pad_node, "", "ele", "empty file"},
      {"cut_node", "4 3 1 0\n" + kPad + "0 0 0 0 5\n1 1 0", kGoodEle, "node",
       "expected 5 fields, found 3"},
      {"cut_ele", pad_node, "1 4 0\n" + kPad + "0 0 1 2", "ele", "expected 5 fields, found 4"},
      {"nan_node", "4 3 1 0\n" + kPad + "0 0 0 0 5\n1 nan 0 0 6\n", kGoodEle, "node",
       "NaN coordinate"},
      {"inf_attribute", "4 3 1 0\n" + kPad + "0 0 0 0 inf\n", kGoodEle, "node",
       "infinite attribute"},
      {"nan_id", "4 3 1 0\n" + kPad + "nan 0 0 0 5\n", kGoodEle, "node",
       "node id is not an integer: 'nan'"},
      {"imax", pad_node, "1 4 0\n0 0 1 2 2147483647\n", "ele",
       "vertex index 2147483647 out of range [0, 4)"},
      {"imax1", pad_node, "1 4 0\n0 0 1 2 2147483648\n", "ele",
       "vertex index 2147483648 out of range [0, 4)"},
      {"first_id_max", "1 3 0 0\n" + kPad + "9223372036854775807 0 0 0\n", kGoodEle, "node",
       "first node id must be 0 or 1"},
  };
  for (const auto& c : cases) expect_tetgen_refused(c.name, c.node, c.ele, c.bad, c.phrase);
}

TEST(HostileTetGen, FaceSharedByThreeTets) {
  std::string node = "6 3 0 0\n", ele = "3 4 0\n";
  for (size_t v = 0; v < 6; ++v) {
    node += std::to_string(v);
    for (size_t k = 0; k < 3; ++k) node += " " + std::to_string(kThreeOnAFaceXyz[3 * v + k]);
    node += "\n";
  }
  for (size_t t = 0; t < 3; ++t) {
    ele += std::to_string(t);
    for (size_t k = 0; k < 4; ++k) ele += " " + std::to_string(kThreeOnAFaceTets[4 * t + k]);
    ele += "\n";
  }
  expect_tetgen_refused("three", node, ele, "ele", "a face is shared by more than two cells");
}

// --- transfer functions ---------------------------------------------------------------------

std::string render_tf(const std::string& tf) {
  return "render --scene cube:2 --backend cpu --size 8 --quiet --tf " + tf + " --out " + out_png();
}

TEST(HostileTransferFunction, AbsurdFiles) {
  std::string many, million;
  for (int i = 0; i < 1000000; ++i) {
    char line[48];
    std::snprintf(line, sizeof line, "%.7f 0.5 0.5 0.5 1\n", i / 1e6);
    million += line;
    if (i < 300) many += line;
  }
  const Case cases[] = {
      {"zero_bytes.tf", "", "no control points"},
      {"comments.tf", "# s r g b a\n\n", "no control points"},
      {"many.tf", many, "line 257: more than 256 control points"},
      // sized before it is read: a transfer function is a few KiB
      {"million.tf", million, "million.tf: 24000000 bytes, more than the 1048576"},
      {"cut.tf", "0 0 0 0 0\n1 1 1", "line 2: expected 5 numbers `s r g b a`, found 3 fields"},
      {"six.tf", "0 0 0 0 0 0\n", "found 6 fields"},
      {"huge_a.tf", "0 0 0 0 1e300\n", "extinction 1e+300 is too large"},
      {"overflow.tf", "0 0 0 0 1e999\n", "a is not a number: '1e999'"},
      {"hex.tf", "0 0 0 0 0x10\n", "a is not a number: '0x10'"},
      // std::strtod stopped at the NUL and took "0.5" (found by reading, fixed).
      {"nul.tf", std::string("0.5\0junk 0 0 0 1\n", 17), "s is not a number"},
  };
  for (const auto& c : cases) {
    const std::string path = put(c.name, c.text);
    expect_refused(render_tf(path), path, c.phrase);
  }
  const char* names[5] = {"s", "r", "g", "b", "a"};
  for (int field = 0; field < 5; ++field)
    for (const char* value : {"nan", "inf", "-inf"}) {
      std::string v[5] = {"0.5", "0.5", "0.5", "0.5", "1"};
      v[field] = value;
      const std::string path = put("f" + std::to_string(field) + value + ".tf",
                                   v[0] + " " + v[1] + " " + v[2] + " " + v[3] + " " + v[4] + "\n");
      expect_refused(render_tf(path), path, std::string(names[field]) + " is not finite");
    }
}

// A device, a FIFO or a directory given as a file: refused at once.  (Read
// as a stream, /dev/zero was one endless line: memory until the OOM killer.)
TEST(HostileTransferFunction, DevicesFifosAndDirectoriesAreRefused) {
  const std::string fifo = dir() + "/fifo.tf";
  ASSERT_EQ(std::system(("mkfifo " + fifo).c_str()), 0);
  for (const std::string& path : {std::string("/dev/zero"), fifo, dir()})
    expect_refused(render_tf(path), path, "not a regular file");
}

// The same for meshes and images: opening a FIFO waited for a writer (the
// run hung), reading /dev/zero as an image took 4 GiB before failing.
TEST(HostileFiles, DevicesFifosAndDirectoriesAreRefused) {
  const std::string fifo_off = dir() + "/fifo.off", fifo_png = dir() + "/fifo.png";
  ASSERT_EQ(std::system(("mkfifo " + fifo_off + " " + fifo_png).c_str()), 0);
  expect_refused(render_mesh(fifo_off), fifo_off, "not a regular file");
  expect_refused(render_mesh("/dev/zero"), "/dev/zero", "unknown mesh format");
  const std::string dir_off = dir() + "/dir.off";
  fs::create_directories(dir_off);
  expect_refused(render_mesh(dir_off), dir_off, "not a regular file");
  for (const std::string& path : {std::string("/dev/zero"), fifo_png})
    expect_refused("compare " + path + " " + path, path, "not a regular file", {2});
}

// --- images (pray compare) --------------------------------------------------------------------

// `pray compare` reports unreadable images as bad input: exit 2.
void expect_image_refused(const std::string& path, const std::string& phrase) {
  expect_refused("compare " + path + " " + path, path, phrase, {2});
}

std::string png_chunk(const std::string& type, const std::string& data) {
  std::string out;
  for (int s = 24; s >= 0; s -= 8) out.push_back(char((data.size() >> s) & 0xff));
  out += type + data;
  // CRC-32 of type + data (PNG's polynomial), so that libpng reads the header.
  uint32_t crc = 0xffffffffu;
  for (const char c : type + data) {
    crc ^= uint8_t(c);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1)));
  }
  crc ^= 0xffffffffu;
  for (int s = 24; s >= 0; s -= 8) out.push_back(char((crc >> s) & 0xff));
  return out;
}

std::string png_header(uint32_t width, uint32_t height) {
  std::string ihdr;
  for (const uint32_t v : {width, height})
    for (int s = 24; s >= 0; s -= 8) ihdr.push_back(char((v >> s) & 0xff));
  ihdr += std::string("\x08\x06\x00\x00\x00", 5);  // 8-bit RGBA
  return std::string("\x89PNG\r\n\x1a\n", 8) + png_chunk("IHDR", ihdr);
}

TEST(HostileImage, AbsurdHeadersEmptyAndSpecialFiles) {
  const Case cases[] = {
      {"zero.png", "", "empty file"},
      {"w2e31.ppm", "P6 2147483648 1 255\n", "width out of range"},
      {"h2e62.ppm", "P6 1 4611686018427387904 255\n", "height out of range"},
      {"cut.ppm", "P3 4 4 255\n1 2", "truncated"},
      // libpng refuses sides over png_set_user_limits (65536) and 0 in its header check;
      // a side within the limits but too many pixels is refused before allocating.
      {"png_2e31.png", png_header(0x7fffffffu, 1) + png_chunk("IEND", ""), "Invalid IHDR data"},
      {"png_65537.png", png_header(65537, 1) + png_chunk("IEND", ""), "Invalid IHDR data"},
      {"png_zero.png", png_header(0, 1) + png_chunk("IEND", ""), "Invalid IHDR data"},
      {"png_65536.png", png_header(65536, 65536) + png_chunk("IDAT", "x") + png_chunk("IEND", ""),
       "image size 65536x65536 exceeds the limit"},
      {"png_cut.png", png_header(16, 16), "truncated"},
  };
  for (const auto& c : cases) expect_image_refused(put(c.name, c.text), c.phrase);

  // EXR: a real 4x4 image whose data window then claims 2^30 columns, or is inverted.
  const std::string exr = dir() + "/real.exr";
  ASSERT_EQ(
      run_bounded("render --scene cube:2 --backend cpu --size 4 --quiet --out " + exr).exit_code,
      0);
  const std::string bytes = test::read_file(exr);
  const std::string key("dataWindow\0box2i\0", 17);
  const size_t at = bytes.find(key);
  ASSERT_NE(at, std::string::npos);
  const size_t box = at + key.size() + 4;  // after the attribute's size
  const auto with_box = [&](int32_t xmin, int32_t ymin, int32_t xmax, int32_t ymax) {
    std::string b = bytes;
    const int32_t v[4] = {xmin, ymin, xmax, ymax};
    std::memcpy(&b[box], v, sizeof v);  // little-endian, as EXR stores it
    return b;
  };
  expect_image_refused(put("wide.exr", with_box(0, 0, 1 << 30, 3)),
                       "image size 1073741825x4 exceeds the limit");
  expect_image_refused(put("inverted.exr", with_box(3, 3, 0, 0)), "invalid image size -1x-1");
  expect_image_refused(put("cut.exr", bytes.substr(0, bytes.size() / 2)),
                       "truncated or corrupt file (header)");
  expect_image_refused(dir(), "Is a directory");
  // A display window of 2^27 pixels round a 4x4 image: 2 GiB of made-up
  // transparent pixels from a few hundred bytes.
  std::string display = bytes;
  const std::string dkey("displayWindow\0box2i\0", 20);
  const size_t dat = display.find(dkey);
  ASSERT_NE(dat, std::string::npos);
  const int32_t big[4] = {0, 0, 8191, 16383};
  std::memcpy(&display[dat + dkey.size() + 4], big, sizeof big);
  expect_image_refused(put("display.exr", display), "display window of 8192x16384 in");
}

// Every input is sized before it is read or decoded: an image
// pray compare cannot hold, a transfer function file far larger than 256
// control points need.
TEST(HostileFiles, InputsAreSizedBeforeTheyAreRead) {
  const std::string exr = dir() + "/big.exr";
  ASSERT_EQ(
      run_bounded("render --scene cube:2 --backend cpu --size 512 --quiet --out " + exr).exit_code,
      0);
  expect_refused("compare " + exr + " " + exr, exr, "the image (512x512) needs 4.0 MiB", {2},
                 "PRAY_MEMORY_LIMIT=2M");
  const std::string tf = put("comments.tf", std::string(2 << 20, '#') + "\n0 1 1 1 1\n");
  expect_refused(render_tf(tf), tf, "bytes, more than the 1048576");
}

// --- .vtu (VTK XML) ------------------------------------------------------------------------

// The one-tet .vtu of the fixture writer (tests/support/vtu_fixture.h).
test::VtuGrid one_tet() {
  test::VtuGrid g = test::one_tet_grid();
  g.cell_data = {{"c", "Float64", 1, {5}}};
  return g;
}

// The header of appended array `name` in a raw appended file: its offset.
size_t appended_header(const std::string& text, const std::string& name) {
  const size_t blob = text.find('_', text.find("<AppendedData")) + 1;
  const size_t o = text.find("offset=\"", text.find("Name=\"" + name + "\"")) + 8;
  return blob + std::stoul(text.substr(o, text.find('"', o) - o));
}

TEST(HostileVtu, GiantCountsAndCompressedBlocksThatClaimTooMuch) {
  const test::VtuGrid g = one_tet();
  test::VtuLayout zlib;
  zlib.zlib = true;
  const std::string raw = test::vtu_text(g, {}), z = test::vtu_text(g, zlib);
  const auto set = [](std::string text, size_t at, uint64_t v) {
    std::string bytes(8, '\0');
    for (int i = 0; i < 8; ++i) bytes[size_t(i)] = char((v >> (8 * i)) & 0xff);
    return text.replace(at, 8, bytes);
  };
  const auto replaced = [](std::string text, const std::string& from, const std::string& to) {
    return text.replace(text.find(from), from.size(), to);
  };
  const size_t points = appended_header(z, "Points");
  expect_meshes_refused({
      {"giant_points.vtu",
       replaced(raw, "NumberOfPoints=\"4\"", "NumberOfPoints=\"1000000000000\""),
       "too many points for 32-bit ids: 1000000000000"},
      {"points_2e9.vtu", replaced(raw, "NumberOfPoints=\"4\"", "NumberOfPoints=\"2000000000\""),
       "its header says 48 bytes, the piece's counts need 24000000000"},
      {"cells_2e61.vtu",
       replaced(raw, "NumberOfCells=\"1\"", "NumberOfCells=\"2305843009213693952\""),
       "claims 2305843009213693952 values, more than a file can hold"},
      {"bytes_2e63.vtu", set(raw, appended_header(raw, "Points"), uint64_t(1) << 63),
       "its header says 9223372036854775808 bytes"},
      {"blocks_2e61.vtu", set(z, points, uint64_t(1) << 61),
       "claims 2305843009213693952 compressed blocks"},
      {"block_bytes_2e62.vtu", set(set(z, points + 8, uint64_t(1) << 62), points + 16, 0),
       "its blocks hold 4611686018427387904 bytes"},
      {"compressed_2e62.vtu", set(z, points + 24, uint64_t(1) << 62),
       "claims 4611686018427387904 compressed bytes"},
      {"zero_bytes.vtu", "", "XML: no element found"},
      {"cut.vtu", raw.substr(0, raw.size() / 3), "XML: "},
      {"billion_laughs.vtu",
       "<?xml version=\"1.0\"?><!DOCTYPE l [<!ENTITY a \"aaaaaaaaaa\"><!ENTITY b "
       "\"&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;\">]><VTKFile>&b;</VTKFile>",
       "a document type declaration (DTD) is not allowed"},
      {"nan_cell.vtu",
       test::vtu_text(
           [&] {
             test::VtuGrid n = g;
             n.cell_data[0].values = {std::nan("")};
             n.point_data.clear();
             return n;
           }(),
           {}),
       "DataArray 'c': value 0: NaN scalar"},
  });
}

// --- memory: every allocation that input sizes is checked first -------------------------------

// A .vtu whose points are `bytes` of zeros in zlib blocks of 1 MiB (~1 KiB
// each compressed): a file about a thousandth of what it holds.
std::string inflating_vtu(uint64_t bytes) {
  constexpr uint64_t kBlock = uint64_t(1) << 20;
  const std::string zeros(kBlock, '\0');
  uLongf size = compressBound(uLong(kBlock));
  std::string block(size, '\0');
  compress2(reinterpret_cast<Bytef*>(block.data()), &size,
            reinterpret_cast<const Bytef*>(zeros.data()), uLong(kBlock), 9);
  block.resize(size);
  const uint64_t points = bytes / 12, blocks = (12 * points + kBlock - 1) / kBlock;
  const uint64_t last = 12 * points - (blocks - 1) * kBlock;
  uLongf last_size = compressBound(uLong(last));
  std::string last_block(last_size, '\0');
  compress2(reinterpret_cast<Bytef*>(last_block.data()), &last_size,
            reinterpret_cast<const Bytef*>(zeros.data()), uLong(last), 9);
  last_block.resize(last_size);
  std::string header;
  const auto u64 = [&](uint64_t v) {
    for (int i = 0; i < 8; ++i) header.push_back(char((v >> (8 * i)) & 0xff));
  };
  u64(blocks), u64(kBlock), u64(last == kBlock ? 0 : last);
  for (uint64_t b = 0; b + 1 < blocks; ++b) u64(block.size());
  u64(last_block.size());
  std::string data = header;
  for (uint64_t b = 0; b + 1 < blocks; ++b) data += block;
  data += last_block;
  return "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
         "byte_order=\"LittleEndian\" header_type=\"UInt64\" "
         "compressor=\"vtkZLibDataCompressor\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"" +
         std::to_string(points) +
         "\" NumberOfCells=\"1\">\n<Points>\n<DataArray type=\"Float32\" Name=\"Points\" "
         "NumberOfComponents=\"3\" format=\"appended\" offset=\"0\"/>\n</Points>\n<Cells>\n"
         "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">0 1 2 3</DataArray>\n"
         "<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">4</DataArray>\n"
         "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">10</DataArray>\n</Cells>\n"
         "</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_" +
         data + "\n</AppendedData>\n</VTKFile>\n";
}

constexpr long kMiB = 1024;  // in KiB, as ru_maxrss counts
// ThreadSanitizer's shadow and meta memory grow a process's RSS with what it
// touches, several times over (AddressSanitizer's by an eighth): the bounds
// on a pray run's peak are the plain build's times this.
#ifdef __SANITIZE_THREAD__
constexpr long kRssScale = 5;
#else
constexpr long kRssScale = 1;
#endif

// A 1.2 MB .vtu whose blocks inflate to 1.1 GiB of points reached 1.77 GB
// of RSS under PRAY_MEMORY_LIMIT=200M before it was refused (the piece's
// check came after its points), and ended "exit 1: std::bad_alloc" under
// ulimit -v, which the budget did not count.  The output buffer is checked
// before it is allocated, against every limit.
TEST(HostileVtu, InflatedBlocksAreCheckedBeforeTheyAreAllocated) {
  const std::string path = put("inflates.vtu", inflating_vtu(uint64_t(1100) << 20));
  ASSERT_LT(fs::file_size(path), uint64_t(2) << 20);
  const Measured m = run_measured(render_mesh(path), "PRAY_MEMORY_LIMIT=200M");
  report_row(path, m.run);
  EXPECT_EQ(m.run.exit_code, 2) << m.run.err;
  EXPECT_EQ(lines(m.run.err), 1) << m.run.err;
  EXPECT_NE(m.run.err.find(path + ": decoding DataArray 'Points' (line 6, 288358398 values) "
                                  "needs 1.1 GiB, 200.0 MiB available (PRAY_MEMORY_LIMIT)"),
            std::string::npos)
      << m.run.err;
  EXPECT_LT(m.peak_kib, 150 * kMiB * kRssScale) << "allocated before it was refused";
#ifndef PRAY_TEST_SANITIZED  // their shadow memory does not run under an address-space limit
  expect_refused(render_mesh(path), path, "available (RLIMIT_AS, ulimit -v)", {2}, "",
                 "ulimit -v 1000000");
#endif
}

// A 50 MB .vtu of <a/> elements grew its XML tree to 2.3 GB under
// PRAY_MEMORY_LIMIT=300M.  The tree is counted as it grows.
TEST(HostileVtu, AnElementTreeIsSizedWhileItGrows) {
  std::string text = "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\">";
  text.reserve(size_t(20) << 20);
  while (text.size() < (size_t(20) << 20)) text += "<a/><a/><a/><a/><a/><a/><a/><a/>";
  const std::string path = put("elements.vtu", text + "</VTKFile>\n");
  const Measured m = run_measured(render_mesh(path), "PRAY_MEMORY_LIMIT=100M");
  report_row(path, m.run);
  EXPECT_EQ(m.run.exit_code, 2) << m.run.err;
  EXPECT_EQ(lines(m.run.err), 1) << m.run.err;
  EXPECT_NE(m.run.err.find(path + ": its XML element tree needs "), std::string::npos) << m.run.err;
  EXPECT_NE(m.run.err.find(", 100.0 MiB available (PRAY_MEMORY_LIMIT)"), std::string::npos)
      << m.run.err;
  EXPECT_LT(m.peak_kib, 250 * kMiB * kRssScale) << "the tree grew past the budget";
}

#ifndef PRAY_TEST_SANITIZED
// Under ulimit -v the budget counted MemAvailable and the cgroups only: a
// frame (--size 16384: 19 GiB) and the entry lists of 150 stacked slabs at
// 1024^2 with one tile (depth complexity 150) ended "exit 1:
// std::bad_alloc".  RLIMIT_AS counts: the frame is refused at start-up,
// the slabs' tile is rendered in parts (the same image).
TEST(HostileRender, TheAddressSpaceLimitIsPartOfTheBudget) {
  expect_refused("render --scene cube:4 --backend cpu --size 16384 --quiet", "--size 16384",
                 "available (RLIMIT_AS, ulimit -v)", {2}, "", "ulimit -v 3000000");
  const std::string mesh = put("slabs150.off", test::slabs_off(150));
  const std::string args = "render --backend cpu --size 1024 --tiles regular:1 --quiet --mesh " +
                           mesh + " --out " + dir() + "/slabs_";
  const test::RunResult limited =
      run_bounded(args + "limited.png --stats " + dir() + "/slabs.json", "", "ulimit -v 700000");
  report_row(mesh, limited);
  EXPECT_EQ(limited.exit_code, 0) << limited.err;
  EXPECT_EQ(limited.err, "");
  const test::RunResult free = run_bounded(args + "free.png");
  ASSERT_EQ(free.exit_code, 0) << free.err;
  EXPECT_EQ(test::read_file(dir() + "/slabs_limited.png"),
            test::read_file(dir() + "/slabs_free.png"));
  const std::string stats = test::read_file(dir() + "/slabs.json");
  EXPECT_EQ(stats.find("\"split_regions\": 0,"), std::string::npos) << "rendered whole";
  fs::remove(dir() + "/slabs_limited.png"), fs::remove(dir() + "/slabs_free.png");
}
#endif

// --- views and ranges that lost every ray without a word ------------------------------------

// A parallel scale of 1e-19 put the mesh 10^20 pixels out: the traversal's
// products overflowed and every ray was lost (exit 0, a black image, a
// warning that blamed the mesh); a view angle of 1e-300 degrees the same.
TEST(HostileView, ViewsThatMagnifyPastFloatAreRefused) {
  const std::string base =
      "render --scene cube:8 --backend cpu --size 64 --quiet --out " + out_png() + " ";
  const Case cases[] = {
      {"--camera-parallel-scale 1e-19",
       "the view puts the mesh 3.2e+20 pixels out (screen coordinates at most 2^40)", ""},
      {"--camera-view-angle 1e-300",
       "a view angle of 1e-300 degrees fits the mesh only from "
       "infinitely far",
       ""},
      {"--camera-view-angle 1e-300 --camera-position 0.1,0.1,5",
       "the view puts the mesh more than 3.4e+38 pixels out (screen coordinates at most "
       "2^40): it magnifies the mesh too much; widen --camera-view-angle",
       ""},
      {"--camera-view-angle 1e-100",
       "the mesh's perspective depths differ by 0 of their size, less than float resolves", ""},
  };
  for (const auto& c : cases) {
    const test::RunResult r = run_bounded(base + c.name);
    report_row(c.name, r);
    SCOPED_TRACE(c.name);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("pray: error: camera: " + c.text), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out_png()));
  }
  // Narrow, not degenerate: float's depths lose digits, said once.
  const test::RunResult narrow = run_bounded(base + "--camera-view-angle 1e-4");
  report_row("--camera-view-angle 1e-4", narrow);
  EXPECT_EQ(narrow.exit_code, 0) << narrow.err;
  EXPECT_EQ(lines(narrow.err), 1) << narrow.err;
  EXPECT_NE(narrow.err.find("warning: camera: the mesh's perspective depths differ by 9.5e-07 of "
                            "their size, too little for float"),
            std::string::npos)
      << narrow.err;
  fs::remove(out_png());
}

// --range 0,1e-300 normalised values near 1 to 1e300: float overflowed and
// rays were lost, the warning blaming the mesh.  Values that far outside
// are held (they take the end colours either way), with one warning.
TEST(HostileView, ADegenerateRangeLosesNoRay) {
  const std::string stats = dir() + "/range.json";
  for (const char* range : {"0,1e-38", "0,1e-300", "-1e-300,0"}) {
    const test::RunResult r =
        run_bounded(std::string("render --scene cube:8 --backend cpu --size 64 --quiet --stats ") +
                    stats + " --range " + range);
    report_row(std::string("--range ") + range, r);
    SCOPED_TRACE(range);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("scalar value(s) lie more than 2^20 times the width of --range"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find("lost ray"), std::string::npos) << r.err;
    EXPECT_NE(test::read_file(stats).find("\"lost_rays\": 0"), std::string::npos);
    fs::remove(stats);
  }
}

// --- pieces and series that disagreed without a word ----------------------------------------

// Two tets sharing the face (0, 1, 2) as two .pvtu pieces.  Their GlobalIds
// give the shared points the same ids, or (conflict) give the second
// piece's apex the id of a shared point: merged by ids that made one
// stretched cell.
std::string two_pieces(const std::string& name, bool conflict) {
  const auto piece = [&](const std::vector<double>& points, const std::vector<double>& ids) {
    test::VtuGrid g = test::one_tet_grid();
    g.points = points;
    g.point_data.push_back({"gid", "Int64", 1, ids});
    std::string text = test::vtu_text(g, {});
    const std::string from = "<PointData>";
    return text.replace(text.find(from), from.size(), "<PointData GlobalIds=\"gid\">");
  };
  put(name + "_0.vtu", piece({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 1, 2, 3}));
  put(name + "_1.vtu",
      piece({0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 0, -1}, {0, 2, 1, conflict ? 1.0 : 4.0}));
  return put(name + ".pvtu",
             "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\">\n"
             "<PUnstructuredGrid>\n<Piece Source=\"" +
                 name + "_0.vtu\"/>\n<Piece Source=\"" + name +
                 "_1.vtu\"/>\n</PUnstructuredGrid>\n</VTKFile>\n");
}

TEST(HostilePieces, ConflictingGlobalIdsAreNotMergedIntoStretchedCells) {
  const test::RunResult good = run_bounded("info " + two_pieces("ids", false));
  ASSERT_EQ(good.exit_code, 0) << good.err;
  EXPECT_NE(good.out.find("\"vertices\": 5"), std::string::npos) << good.out;
  const std::string path = two_pieces("conflict", true);
  const test::RunResult r = run_bounded("info " + path);
  report_row(path, r);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(path +
                       ": the pieces' GlobalIds conflict (GlobalId 1 names (1, 0, 0) and, "
                       "in " +
                       dir() +
                       "/conflict_1.vtu, (0, 0, -1)): their shared points are merged by "
                       "equal coordinates instead"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.out.find("\"vertices\": 5"), std::string::npos) << r.out;  // not 4
}

// A .pvd whose files name different arrays rendered a different field per
// frame, exit 0.
TEST(HostilePieces, ASeriesShowsOneFieldOrIsRefused) {
  put("f_0.vtu", test::vtu_text(test::one_tet_grid("pressure"), {}));
  put("f_1.vtu", test::vtu_text(test::one_tet_grid("temperature"), {}));
  const std::string pvd =
      put("fields.pvd",
          "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\">\n<Collection>\n"
          "<DataSet timestep=\"0\" file=\"f_0.vtu\"/>\n"
          "<DataSet timestep=\"1\" file=\"f_1.vtu\"/>\n</Collection>\n</VTKFile>\n");
  const std::string common =
      " --backend cpu --size 8 --quiet --frames 2 --out " + dir() + "/f%d.png";
  // with --range the files are read frame by frame: refused at the second
  for (const std::string range : {"", " --range 0,3"}) {
    expect_refused("render --mesh " + pvd + common + range, pvd,
                   dir() + "/f_1.vtu shows the field 'temperature', " + dir() +
                       "/f_0.vtu the field 'pressure': every frame of a series shows one field; "
                       "give --field NAME");
    EXPECT_FALSE(fs::exists(dir() + "/f1.png"));
    fs::remove(dir() + "/f0.png");
  }
}

// --- control bytes from a file never reach the terminal raw ----------------------------------

TEST(HostileMessages, ControlBytesFromTheFileAreEscaped) {
  expect_meshes_refused({
      {"esc.off", "4 1\n" + kPad + "0 0 \x1b[2J\n", "coordinate is not a number: '\\x1b[2J'"},
      {"esc.vtk", kVtkHeader + "POINTS 4 fl\x07oat\n", "unknown data type 'fl\\x07oat'"},
  });
  // VTK percent-decodes array names: %0A is a newline, which split the line.
  const std::string path =
      put("pick.vtk", vtk_file(false) + "FIELD f 1\nbad%0Aname 1 4 float\n0 0 0 0\n");
  expect_refused(render_mesh(path) + " --field nope", path, "(available: s, bad\\x0aname)");
}

// --- regressions found by fuzzing (fuzz/, docs/reliability.md) -------------------------------

// fuzz_mesh: a hexahedron with a negative vertex id read the coordinates
// before the vertex array (RawMesh::add_hexahedron checked only id < count).
TEST(FuzzRegressions, HexahedronWithNegativeIdIsAnErrorNotAWildRead) {
  RawMesh raw;
  raw.source = "hex";
  for (int i = 0; i < 8; ++i) raw.add_vertex(float(i & 1), float((i >> 1) & 1), float(i >> 2), 0);
  raw.add_hexahedron({std::numeric_limits<int32_t>::min(), 1, 3, 2, 4, 5, 7, 6});
  try {
    build_mesh(raw);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pray
