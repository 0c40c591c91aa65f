// The commands agree with each other and with everyday CLI conventions
// (docs/cli.md): `info` reads what `render` reads and names scenes as it
// does; `compare` sets its exit status from thresholds and writes a
// difference image; sizes, colours, defaults in --help, notes about outputs.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace pray
