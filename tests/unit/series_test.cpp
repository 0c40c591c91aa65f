// tests/unit/series_test.cpp — time series: which files a .pvd or a
// 'run_%04d.vtu' pattern names and in what order, and `pray render` over
// them: a frame per file, the range fixed over the series, the stats
// naming each frame's file, and a file with the previous file's mesh
// bringing only its scalars (its frame as a fresh load would render it).
#include "mesh/series.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "io/image.h"
#include "test_support.h"
#include "util/error.h"
#include "vtu_fixture.h"

namespace pray {
namespace {

// Three files: two of the 2^3 mixed box (the field scaled by 1 and 2), then
// the 3^3 box (scaled by 3); a .pvd naming them out of order.
std::string make_series(const std::string& tag) {
  const std::string dir = test::temp_dir(tag);
  for (int t = 0; t < 3; ++t) {
    test::VtuGrid g = test::box_grid(t == 2 ? 3 : 2, test::BoxCells::Mixed);
    for (double& v : g.point_data[0].values) v *= 1 + t;
    char name[32];
    std::snprintf(name, sizeof name, "/run_%04d.vtu", t);
    test::VtuLayout l;
    l.zlib = true;
    test::write_file(dir + name, test::vtu_text(g, l));
  }
  test::write_file(dir + "/run.pvd",
                   "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n"
                   "<Collection>\n<DataSet timestep=\"0.5\" part=\"0\" file=\"run_0001.vtu\"/>\n"
                   "<DataSet timestep=\"0\" file=\"run_0000.vtu\"/>\n"
                   "<DataSet timestep=\"1\" file=\"run_0002.vtu\"/>\n</Collection>\n</VTKFile>\n");
  test::write_file(dir + "/run_12.vtu.bak", "not part of the series");
  test::write_file(dir + "/run_x.vtu", "not part of the series");
  return dir;
}

std::string error_of(const std::string& path) {
  try {
    list_mesh_series(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Series, PvdAndPatternsNameTheirFilesInOrder) {
  const std::string dir = make_series("series-list");
  EXPECT_TRUE(is_mesh_series(dir + "/run.pvd"));
  EXPECT_TRUE(is_mesh_series(dir + "/run_%04d.vtu"));
  EXPECT_FALSE(is_mesh_series(dir + "/run_0000.vtu"));
  const auto pvd = list_mesh_series(dir + "/run.pvd");
  ASSERT_EQ(pvd.size(), 3u);
  EXPECT_EQ(pvd[0].path, dir + "/run_0000.vtu");  // by timestep, relative to the .pvd
  EXPECT_EQ(pvd[1].path, dir + "/run_0001.vtu");
  EXPECT_EQ(pvd[1].time, 0.5);
  const auto pattern = list_mesh_series(dir + "/run_%04d.vtu");
  ASSERT_EQ(pattern.size(), 3u);
  EXPECT_EQ(pattern[2].path, dir + "/run_0002.vtu");
  EXPECT_EQ(pattern[2].time, 2);
  // A gap and numbers past the width: by number, not by name.
  test::write_file(dir + "/run_10000.vtu", "");
  test::write_file(dir + "/run_0007.vtu", "");
  const auto more = list_mesh_series(dir + "/run_%04d.vtu");
  ASSERT_EQ(more.size(), 5u);
  EXPECT_EQ(more[3].path, dir + "/run_0007.vtu");
  EXPECT_EQ(more[4].path, dir + "/run_10000.vtu");
  EXPECT_EQ(list_mesh_series(dir + "/run_%d.vtu").size(), 1u);  // only run_10000: no zeros
  EXPECT_NE(error_of(dir + "/none_%03d.vtu").find("no file matches the pattern"),
            std::string::npos);
  const auto pvd_with = [&](const std::string& name, const std::string& body) {
    return test::write_file(dir + "/" + name, "<VTKFile type=\"Collection\"><Collection>" + body +
                                                  "</Collection></VTKFile>");
  };
  EXPECT_NE(error_of(pvd_with("parts.pvd", "<DataSet part=\"1\" file=\"a.vtu\"/>"))
                .find("pray renders one dataset per timestep"),
            std::string::npos);
  EXPECT_NE(error_of(pvd_with("twice.pvd",
                              "<DataSet timestep=\"1\" file=\"a.vtu\"/>"
                              "<DataSet timestep=\"1\" file=\"b.vtu\"/>"))
                .find("two DataSets at timestep 1"),
            std::string::npos);
  EXPECT_NE(error_of(pvd_with("empty.pvd", "")).find("names no DataSet"), std::string::npos);
  EXPECT_NE(error_of(pvd_with("nan.pvd", "<DataSet timestep=\"x\" file=\"a.vtu\"/>"))
                .find("timestep 'x' is not a number"),
            std::string::npos);
}

TEST(Series, RenderAFramePerFileWithOneRange) {
  const std::string dir = make_series("series-render");
  const std::string common = " --backend cpu --size 48 --rotate 20,30,0 --quiet";
  const auto r = test::run_pray("render --mesh " + dir + "/run.pvd --stride 0" + common +
                                " --out " + dir + "/f_%02d.exr --stats " + dir + "/s.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(test::read_file(dir + "/s.json"));
  ASSERT_EQ(j["frames"].size(), 3u);
  const char* kinds[] = {"built", "scalars only", "built"};
  for (int f = 0; f < 3; ++f) {
    const auto& s = j["frames"][size_t(f)]["series"];
    EXPECT_EQ(s["file"], dir + "/run_000" + std::to_string(f) + ".vtu");
    EXPECT_EQ(s["mesh"], kinds[f]);
    EXPECT_EQ(j["frames"][size_t(f)]["lost_rays"], 0);
  }
  // The range is the union, f = x + 2y + 3z over [0, 3]^3 times 3: [0, 54],
  // and the opacity unit distance the first file's.  Every frame is what its
  // file alone renders with that range and unit (frame 1, the scalars-only
  // one, included), bitwise.
  const double unit = j["config"]["opacity_unit_distance"].get<double>();
  char unit_text[32];
  std::snprintf(unit_text, sizeof unit_text, "%.17g", unit);
  for (int f = 0; f < 3; ++f) {
    const std::string alone = dir + "/alone.exr";
    const auto one = test::run_pray("render --mesh " + dir + "/run_000" + std::to_string(f) +
                                    ".vtu --range 0,54 --opacity-unit-distance " + unit_text +
                                    common + " --out " + alone);
    ASSERT_EQ(one.exit_code, 0) << one.err;
    EXPECT_EQ(read_image(alone).rgba, read_image(dir + "/f_0" + std::to_string(f) + ".exr").rgba)
        << "frame " << f;
  }
  // A series holds the camera still by default; --stride turns the view per frame.
  const auto still = test::run_pray("render --mesh '" + dir + "/run_%04d.vtu'" + common +
                                    " --stats " + dir + "/still.json");
  ASSERT_EQ(still.exit_code, 0) << still.err;
  const auto held = nlohmann::json::parse(test::read_file(dir + "/still.json"));
  for (const auto& frame : held["frames"]) EXPECT_EQ(frame["angles"][1], 30.0);
  EXPECT_EQ(held["config"]["stride"], 0.0);
  const auto turning = test::run_pray("render --mesh '" + dir + "/run_%04d.vtu' --stride 15" +
                                      common + " --stats " + dir + "/t.json");
  ASSERT_EQ(turning.exit_code, 0) << turning.err;
  const auto t = nlohmann::json::parse(test::read_file(dir + "/t.json"));
  EXPECT_EQ(t["frames"][2]["angles"][1], 60.0);
  const auto wrong = test::run_pray("render --mesh " + dir + "/run.pvd --frames 5" + common);
  EXPECT_EQ(wrong.exit_code, 2) << wrong.err;
  EXPECT_NE(wrong.err.find("has 3 files, one frame each"), std::string::npos) << wrong.err;
  // --pipeline plans a frame before the one before it has rendered: not
  // with a series, whose frames' meshes are read as they start
  const auto piped = test::run_pray("render --mesh " + dir + "/run.pvd --pipeline" + common);
  EXPECT_EQ(piped.exit_code, 2) << piped.err;
  EXPECT_NE(piped.err.find("--pipeline: not with a time series"), std::string::npos) << piped.err;
}

}  // namespace
}  // namespace pray
