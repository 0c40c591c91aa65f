// The commands agree with each other and with everyday CLI conventions
// (docs/cli.md): `info` reads what `render` reads and names scenes as it
// does; `compare` sets its exit status from thresholds and writes a
// difference image; sizes, colours, defaults in --help, notes about outputs.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "io/image.h"
#include "test_support.h"
#include "vtu_fixture.h"

namespace pray {
namespace {

using test::run_pray;

nlohmann::json json_of(const test::RunResult& r) {
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

// A .pvd of two .vtu files and a .pvtu of one piece.
std::string make_inputs(const std::string& tag) {
  const std::string dir = test::temp_dir(tag);
  for (int t = 0; t < 2; ++t) {
    test::VtuGrid g = test::box_grid(2, test::BoxCells::Hexahedra);
    for (double& v : g.point_data[0].values) v *= 1 + t;
    test::write_file(dir + "/run_000" + std::to_string(t) + ".vtu", test::vtu_text(g, {}));
  }
  test::write_file(
      dir + "/run.pvd",
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n"
      "<Collection>\n<DataSet timestep=\"0\" file=\"run_0000.vtu\"/>\n"
      "<DataSet timestep=\"2.5\" file=\"run_0001.vtu\"/>\n</Collection>\n</VTKFile>\n");
  test::write_file(dir + "/whole.pvtu",
                   "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"0.1\">\n"
                   "<PUnstructuredGrid GhostLevel=\"0\">\n<PPointData><PDataArray type=\"Float32\" "
                   "Name=\"f\"/></PPointData>\n<PPoints><PDataArray type=\"Float32\" "
                   "NumberOfComponents=\"3\"/></PPoints>\n<Piece Source=\"run_0000.vtu\"/>\n"
                   "</PUnstructuredGrid>\n</VTKFile>\n");
  return dir;
}

TEST(CliParity, InfoReadsEveryInputRenderReads) {
  const std::string dir = make_inputs("parity-info");
  const auto one = json_of(run_pray("info " + dir + "/run_0000.vtu"));
  for (const std::string series : {"/run.pvd", "/run_%04d.vtu"}) {
    SCOPED_TRACE(series);
    const auto j = json_of(run_pray("info '" + dir + series + "'"));
    ASSERT_TRUE(j.contains("series"));
    EXPECT_EQ(j["series"]["count"], 2);
    EXPECT_EQ(j["series"]["files"][1]["file"], dir + "/run_0001.vtu");
    EXPECT_EQ(j["tets"], one["tets"]);
    EXPECT_EQ(j["scalar_range"], one["scalar_range"]);
    EXPECT_EQ(json_of(run_pray("info --mesh '" + dir + series + "'"))["series"]["count"], 2);
  }
  EXPECT_EQ(json_of(run_pray("info '" + dir + "/run.pvd'"))["series"]["files"][1]["time"], 2.5);
  EXPECT_EQ(json_of(run_pray("info " + dir + "/whole.pvtu"))["tets"], one["tets"]);
  // Scenes: info's scene:NAME and render's --scene NAME, in both commands.
  const auto scene = json_of(run_pray("info scene:cube:3"));
  EXPECT_EQ(json_of(run_pray("info --scene cube:3")), scene);
  EXPECT_EQ(json_of(run_pray("info --scene scene:cube:3")), scene);
  EXPECT_EQ(run_pray("render --scene scene:cube:3 --size 8 --backend cpu --quiet").exit_code, 0);
  const auto both = run_pray("info scene:cube:3 --scene cube:3");
  EXPECT_EQ(both.exit_code, 2) << both.err;
}

// Two 4 x 2 images differing in one pixel by 0.25 in red.
void write_pair(const std::string& dir) {
  Image a(4, 2), b(4, 2);
  for (size_t i = 0; i < a.rgba.size(); ++i) a.rgba[i] = b.rgba[i] = float(i % 5) / 8;
  b.pixel(2, 1)[0] += 0.25f;
  write_image(dir + "/a.exr", a);
  write_image(dir + "/b.exr", b);
}

TEST(CliParity, CompareSetsItsExitStatusAndWritesADifferenceImage) {
  const std::string dir = test::temp_dir("parity-compare");
  write_pair(dir);
  const std::string a = dir + "/a.exr", b = dir + "/b.exr";
  // Identical images: PSNR is null (infinite), valid JSON.
  const auto same = run_pray("compare " + a + " " + a + " --max-rmse 0");
  ASSERT_EQ(same.exit_code, 0) << same.err;
  const auto s = nlohmann::json::parse(same.out);
  EXPECT_TRUE(s["psnr"].is_null());
  EXPECT_EQ(s["within"], true);
  EXPECT_EQ(s["rmse"], 0.0);
  // Without thresholds the exit status is 0 whatever the difference.
  EXPECT_EQ(run_pray("compare " + a + " " + b).exit_code, 0);
  const auto beyond = run_pray("compare " + a + " " + b + " --max-abs 0.1");
  EXPECT_EQ(beyond.exit_code, 1) << beyond.err;
  const auto j = nlohmann::json::parse(beyond.out);
  EXPECT_EQ(j["within"], false);
  EXPECT_DOUBLE_EQ(j["max_abs"].get<double>(), 0.25);
  EXPECT_EQ(j["thresholds"]["max_abs"], 0.1);
  EXPECT_TRUE(j["thresholds"]["max_rmse"].is_null());
  EXPECT_EQ(run_pray("compare " + a + " " + b + " --max-abs 0.25 --max-rmse 0.1").exit_code, 0);
  EXPECT_EQ(run_pray("compare " + a + " " + b + " --max-abs 1 --max-rmse 0.01").exit_code, 1);
  EXPECT_EQ(run_pray("compare " + a + " " + b + " --max-rmse -1").exit_code, 2);
  // The difference image: |A - B| per channel in EXR, scaled to white in PNG.
  ASSERT_EQ(run_pray("compare " + a + " " + b + " --diff " + dir + "/d.exr").exit_code, 0);
  const Image d = read_image(dir + "/d.exr");
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x)
      for (int c = 0; c < 4; ++c)
        EXPECT_EQ(d.pixel(x, y)[c], x == 2 && y == 1 && c == 0 ? 0.25f : 0.0f) << x << y << c;
  ASSERT_EQ(run_pray("compare " + a + " " + b + " --diff " + dir + "/d.png").exit_code, 0);
  const Image png = read_image(dir + "/d.png");
  EXPECT_EQ(png.pixel(2, 1)[0], 1.0f);
  EXPECT_EQ(png.pixel(0, 0)[0], 0.0f);
  EXPECT_EQ(png.pixel(0, 0)[3], 1.0f);
  EXPECT_EQ(run_pray("compare " + a + " " + b + " --diff " + dir + "/d.jpg").exit_code, 2);
}

std::pair<int, int> size_of(const std::string& options) {
  const std::string dir = test::temp_dir("parity-size");
  const auto r = run_pray("render --scene cube:2 --backend cpu --quiet " + options + " --out " +
                          dir + "/i.exr");
  if (r.exit_code != 0) return {-r.exit_code, 0};
  const Image i = read_image(dir + "/i.exr");
  return {i.width, i.height};
}

TEST(CliParity, SizesAreNOrWxHAndOneSideAloneIsASquare) {
  EXPECT_EQ(size_of("--size 48x20"), std::make_pair(48, 20));
  EXPECT_EQ(size_of("--size 24X36"), std::make_pair(24, 36));
  EXPECT_EQ(size_of("--size 30"), std::make_pair(30, 30));
  EXPECT_EQ(size_of("--width 26"), std::make_pair(26, 26));
  EXPECT_EQ(size_of("--height 22"), std::make_pair(22, 22));
  EXPECT_EQ(size_of("--width 30 --height 12"), std::make_pair(30, 12));
  for (const char* bad : {"--size 30x", "--size x30", "--size 3x4x5", "--size -4", "--size 20y4",
                          "--size 20 --width 4"})
    EXPECT_EQ(size_of(bad).first, -2) << bad;
}

TEST(CliParity, HelpShowsTheDefaults) {
  const auto r = run_pray("render --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* shown : {"--size TEXT=512", "--tf TEXT=Cool to Warm", "--density FLOAT=1",
                            "--rotate TEXT=0,0,0", "--backend TEXT=auto", "--tolerance FLOAT=0.001",
                            "--tile-split-ratio,--p FLOAT=2.9", "--background TEXT=0,0,0"})
    EXPECT_NE(r.out.find(shown), std::string::npos) << shown << "\n" << r.out;
  EXPECT_NE(r.out.find("rotation angles in degrees about x, y and z"), std::string::npos);
}

TEST(CliParity, BackgroundsByNameHexOrNumbers) {
  const std::string dir = test::temp_dir("parity-background");
  const std::pair<const char*, std::array<int, 3>> cases[] = {
      {"white", {255, 255, 255}},  {"#ff8000", {255, 128, 0}}, {"#0F8", {0, 255, 136}},
      {"Paraview", {82, 87, 110}}, {"0.5,0,1", {128, 0, 255}}, {"grey", {128, 128, 128}}};
  for (const auto& [given, want] : cases) {
    const std::string out = dir + "/b.png";
    ASSERT_EQ(run_pray(std::string("render --scene cube:2 --size 16 --backend cpu --quiet "
                                   "--background '") +
                       given + "' --out " + out)
                  .exit_code,
              0)
        << given;
    const Image i = read_image(out);  // a corner: no mesh, the background alone
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(int(std::lround(i.pixel(0, 0)[c] * 255)), want[size_t(c)]) << given << c;
  }
  for (const char* bad : {"mauve", "#12345", "#gg0000", "1,2,3", "0.5,0.5"}) {
    const auto r = run_pray(std::string("render --scene cube:2 --size 8 --backend cpu --quiet "
                                        "--background '") +
                            bad + "'");
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.err.find("--background"), std::string::npos) << r.err;
  }
}

TEST(CliParity, NotesSayWhatIsAndIsNotWritten) {
  const std::string dir = test::temp_dir("parity-notes");
  const std::string render = "render --scene cube:2 --size 8 --backend cpu";
  auto r = run_pray(render);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.err.find("no --out: rendered, but no image is written"), std::string::npos) << r.err;
  r = run_pray(render + " --stats " + dir + "/s.json");
  EXPECT_NE(r.err.find("no --out: no image is written, only the statistics (--stats)"),
            std::string::npos)
      << r.err;
  // --out into a folder that does not exist: created, with a note.
  r = run_pray(render + " --out " + dir + "/new/deeper/i.png");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir + "/new/deeper/i.png"));
  EXPECT_NE(r.err.find("created the folder " + dir + "/new/deeper"), std::string::npos) << r.err;
  r = run_pray(render + " --out " + dir + "/new/deeper/j.png");
  EXPECT_EQ(r.err.find("created the folder"), std::string::npos) << r.err;
  // The plain-word name of --p.
  ASSERT_EQ(
      run_pray(render + " --quiet --tile-split-ratio 3.5 --stats " + dir + "/p.json").exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(test::read_file(dir + "/p.json"))["config"]["p"], 3.5);
}

}  // namespace
}  // namespace pray
