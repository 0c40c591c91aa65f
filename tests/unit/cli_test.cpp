// The pray command line: exit codes, one-line errors, outputs (docs/cli.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/image.h"
#include "test_support.h"

namespace pray {
namespace {

using test::run_pray;

int line_count(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// A valid two-tet .off mesh, and variations that break it.
const char* kGoodOff = "5 2\n0 0 0 0\n1 0 0 1\n0 1 0 2\n0 0 1 3\n1 1 1 4\n0 1 2 3\n1 2 3 4\n";

struct BadCase {
  const char* name;
  const char* text;
  const char* phrase;  // expected in the error line
};

TEST(Cli, EveryBadInputOfTheSpecExitsTwoWithOneLine) {
  const std::string dir = test::temp_dir("cli-bad");
  const BadCase cases[] = {
      {"truncated", "5 2\n0 0 0 0\n1 0 0 1\n0 1 0 2\n", "trunc"},
      {"empty", "", "empty file"},
      {"wrong_counts", "5 3\n0 0 0 0\n1 0 0 1\n0 1 0 2\n0 0 1 3\n1 1 1 4\n0 1 2 3\n1 2 3 4\n",
       "line 8: truncated: expected 3 tetrahedra, found 2"},
      {"index_range", "5 2\n0 0 0 0\n1 0 0 1\n0 1 0 2\n0 0 1 3\n1 1 1 4\n0 1 2 3\n1 2 3 9\n",
       "range"},
      {"nan", "5 2\n0 0 0 0\n1 nan 0 1\n0 1 0 2\n0 0 1 3\n1 1 1 4\n0 1 2 3\n1 2 3 4\n",
       "line 3: NaN coordinate"},
      {"inf", "5 2\n0 0 0 0\n1 0 0 inf\n0 1 0 2\n0 0 1 3\n1 1 1 4\n0 1 2 3\n1 2 3 4\n",
       "line 3: infinite scalar"},
      {"zero_volume", "5 2\n0 0 0 0\n1 0 0 1\n0 1 0 2\n0 0 1 3\n1 1 0 4\n0 1 2 3\n0 1 2 4\n",
       "zero volume"},
      {"repeated_vertex", "5 2\n0 0 0 0\n1 0 0 1\n0 1 0 2\n0 0 1 3\n1 1 1 4\n0 1 2 3\n1 2 2 4\n",
       "repeated"},
      {"non_manifold",
       "6 3\n0 0 0 0\n1 0 0 1\n0 1 0 2\n0 0 1 3\n0 0 -1 4\n0.1 0.1 -1 5\n0 1 2 3\n0 2 1 4\n0 2 1 "
       "5\n",
       "more than two"},
  };
  for (const auto& c : cases) {
    const std::string path = test::write_file(dir + "/" + c.name + ".off", c.text);
    const auto r = run_pray("render --mesh " + path + " --backend cpu --size 16 --quiet --out " +
                            dir + "/" + c.name + ".png");
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
    EXPECT_EQ(line_count(r.err), 1) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(path), std::string::npos) << c.name << ": " << r.err;
    EXPECT_FALSE(std::string(c.phrase).empty()) << c.name << ": every case names its problem";
    EXPECT_NE(r.err.find(c.phrase), std::string::npos) << c.name << ": " << r.err;
    // nothing written half-way: not even an empty file (read_file gives ""
    // for a missing file and an empty leftover alike)
    EXPECT_FALSE(std::filesystem::exists(dir + "/" + c.name + ".png")) << c.name;
  }
}

TEST(Cli, RepairDropsDegenerateCellsWithAWarning) {
  const std::string dir = test::temp_dir("cli-repair");
  const std::string path = test::write_file(
      dir + "/z.off", "5 2\n0 0 0 0\n1 0 0 1\n0 1 0 2\n0 0 1 3\n1 1 0 4\n0 1 2 3\n0 1 2 4\n");
  const auto r = run_pray("render --mesh " + path + " --repair --backend cpu --size 16 --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("dropped 1 degenerate"), std::string::npos) << r.err;
}

TEST(Cli, InfoPrintsTheSpecFields) {
  const std::string dir = test::temp_dir("cli-info");
  const std::string path = test::write_file(dir + "/m.off", kGoodOff);
  const auto r = run_pray("info " + path);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key :
       {"vertices", "tets", "external_faces", "bounds", "scalar_range", "bytes_per_tet",
        "reoriented_tets", "degenerate_tets", "non_manifold_faces"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["tets"], 2);
  EXPECT_EQ(j["vertices"], 5);
  EXPECT_EQ(j["external_faces"], 6);
  EXPECT_EQ(j["reoriented_tets"], 0);
  const std::string flipped =
      test::write_file(dir + "/flip.off", "4 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 2 1 3\n");
  const auto rr = run_pray("info " + flipped);
  ASSERT_EQ(rr.exit_code, 0) << rr.err;
  EXPECT_EQ(nlohmann::json::parse(rr.out)["reoriented_tets"], 1);
  // Degenerate cells are reported by info, not fatal.
  const std::string flat = test::write_file(
      dir + "/flat.off", "5 2\n0 0 0 0\n1 0 0 1\n0 1 0 2\n0 0 1 3\n1 1 0 4\n0 1 2 3\n0 1 2 4\n");
  const auto rf = run_pray("info " + flat);
  ASSERT_EQ(rf.exit_code, 0) << rf.err;
  EXPECT_EQ(nlohmann::json::parse(rf.out)["degenerate_tets"], 1);
}

TEST(Cli, RenderWritesImagesStatsAndFrames) {
  const std::string dir = test::temp_dir("cli-render");
  const auto r =
      run_pray("render --scene cube:6 --backend cpu --size 40 --frames 3 --stride 10 --out " + dir +
               "/f_%04d.png --stats " + dir + "/s/stats.json --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int f = 0; f < 3; ++f) {
    const Image im = read_image(dir + "/f_000" + std::to_string(f) + ".png");
    EXPECT_EQ(im.width, 40);
  }
  const auto j = nlohmann::json::parse(test::read_file(dir + "/s/stats.json"));
  EXPECT_EQ(j["version"], 1);
  ASSERT_EQ(j["frames"].size(), 3u);
  EXPECT_EQ(j["frames"][2]["angles"][1], 20.0);
  for (const char* key : {"tiles", "times_ms", "load_imbalance", "rays", "steps", "lost_rays",
                          "raw_bytes", "devices", "estimate_error", "virtual_load_imbalance"})
    EXPECT_TRUE(j["frames"][0].contains(key)) << key;
  EXPECT_EQ(j["summary"]["frames"], 3);
  EXPECT_EQ(j["summary"]["lost_rays"], 0);
  EXPECT_TRUE(j["frames"][0]["estimate_error"].is_null());  // no previous frame
  EXPECT_FALSE(j["frames"][1]["estimate_error"].is_null());
}

// The cpu backend's default is a device a CPU this process may run on, not
// a CPU of the machine: an MPI rank bound to one core (Open MPI's default
// for 2 ranks) or a taskset gets one worker, not two sharing its core.
TEST(Cli, TheCpuBackendTakesTheCpusItMayRunOn) {
  const std::string dir = test::temp_dir("cli-affinity");
  const auto r = test::run_pray(
      "render --scene cube:4 --backend cpu --size 32 --quiet --stats " + dir + "/s.json",
      "taskset -c 0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(test::read_file(dir + "/s.json"));
  EXPECT_EQ(j["config"]["backend_devices"].size(), 1u);
}

TEST(Cli, AJobThatCannotFitInMemoryIsRefusedBeforeAnyWork) {
  const std::string dir = test::temp_dir("cli-mem");
  const auto r =
      run_pray("render --scene cube:64 --size 8192 --backend cpu --quiet --out " + dir + "/a.exr",
               "PRAY_MEMORY_LIMIT=64M");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--size"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("available"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/a.exr"));
  // the mesh part: a frame that fits, a mesh that does not
  const auto m =
      run_pray("render --scene cube:128 --size 64 --backend cpu --quiet", "PRAY_MEMORY_LIMIT=32M");
  EXPECT_EQ(m.exit_code, 2) << m.err;
  EXPECT_NE(m.err.find("building it"), std::string::npos) << m.err;
}

// Files written by VTK 9's vtkUnstructuredGridWriter (datasets/samples,
// regenerated by make_samples.py): they load and render, no ray lost.
TEST(Cli, MeshesWrittenByVtkRender) {
  const std::string dir = test::temp_dir("cli-vtk");
  const std::string samples = std::string(std::getenv("PRAY_SOURCE_DIR")) + "/datasets/samples/";
  for (const char* f : {"vtk9_ascii_51.vtk", "vtk9_binary_51.vtk", "vtk9_ascii_42.vtk",
                        "vtk9_binary_42.vtk", "vtk9_hexes.vtk", "meshio_binary_51.vtk"}) {
    const auto r = run_pray("render --mesh " + samples + f +
                            " --backend cpu --size 48 --rotate 20,30,0 --quiet --stats " + dir +
                            "/s.json --out " + dir + "/a.png");
    ASSERT_EQ(r.exit_code, 0) << f << ": " << r.err;
    const auto j = nlohmann::json::parse(test::read_file(dir + "/s.json"));
    EXPECT_GT(j["frames"][0]["rays"].get<int>(), 100) << f;
    EXPECT_EQ(j["frames"][0]["lost_rays"], 0) << f;
  }
}

// .vtu files: the point field by default, a cell field by name (and said
// so when it is the only kind), --cell-to-point, --range; pray info lists
// the arrays as tools/convert.py --list-fields does.
TEST(Cli, VtuFilesRenderWithPointOrCellFields) {
  const std::string dir = test::temp_dir("cli-vtu");
  const std::string mixed =
      std::string(std::getenv("PRAY_SOURCE_DIR")) + "/datasets/samples/vtk9_mixed.vtu";
  const std::string common = " --backend cpu --size 40 --rotate 20,30,0 --quiet --stats " + dir +
                             "/s.json --out " + dir + "/a.png";
  for (const std::string extra : {"", " --field pressure", " --field pressure --cell-to-point",
                                  " --field material --range 1,4"}) {
    const auto r = run_pray("render --mesh " + mixed + extra + common);
    ASSERT_EQ(r.exit_code, 0) << extra << ": " << r.err;
    const auto j = nlohmann::json::parse(test::read_file(dir + "/s.json"));
    EXPECT_EQ(j["frames"][0]["lost_rays"], 0) << extra;
    const bool cells = extra.find("--field") != std::string::npos &&
                       extra.find("--cell-to-point") == std::string::npos;
    EXPECT_EQ(j["mesh"]["field_association"], cells ? "cell" : "point") << extra;
    EXPECT_EQ(j["config"]["range"].is_null(), extra.find("--range") == std::string::npos);
  }
  const auto list = run_pray("info " + mixed + " --list-fields");
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_EQ(list.out, "point temperature 1 0 8\ncell material 1 0 5\ncell pressure 1 1 2\n");
  const auto info = run_pray("info " + mixed);
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_EQ(nlohmann::json::parse(info.out)["arrays"].size(), 3u);
  for (const char* bad : {" --range 2,1", " --range 1", " --range nan,2", " --field nope"}) {
    const auto r = run_pray("render --mesh " + mixed + bad + common);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_EQ(line_count(r.err), 1) << bad << ": " << r.err;
  }
}

TEST(Cli, CompareReportsTheDifference) {
  const std::string dir = test::temp_dir("cli-compare");
  ASSERT_EQ(
      run_pray("render --scene shell:8 --backend cpu --size 32 --quiet --out " + dir + "/a.exr")
          .exit_code,
      0);
  ASSERT_EQ(run_pray("render --scene shell:8 --backend cpu --size 32 --quiet --density 2 --out " +
                     dir + "/b.exr")
                .exit_code,
            0);
  const auto same = run_pray("compare " + dir + "/a.exr " + dir + "/a.exr");
  ASSERT_EQ(same.exit_code, 0) << same.err;
  EXPECT_EQ(nlohmann::json::parse(same.out)["rmse"], 0.0);
  const auto diff = run_pray("compare " + dir + "/a.exr " + dir + "/b.exr");
  const auto j = nlohmann::json::parse(diff.out);
  EXPECT_GT(j["rmse"].get<double>(), 0.0);
  EXPECT_GT(j["pixels_differing"].get<int>(), 0);
  // an image that cannot be read is bad input
  EXPECT_EQ(run_pray("compare " + dir + "/a.exr " + dir + "/missing.exr").exit_code, 2);
}

TEST(Cli, BadOptionsExitTwo) {
  for (const char* args :
       {"render --scene cube:4 --size 0", "render --scene cube:4 --rotate 1,2",
        "render --scene nope:3", "render --scene cube:4 --tf no-such-preset",
        "render --scene cube:4 --backend vulkan", "render --scene cube:4 --tiles regular:0",
        "render --scene cube:4 --integrator simpson", "render --frobnicate",
        "render --scene cube:4 --mesh x.off"}) {
    const auto r = run_pray(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(line_count(r.err), 1) << args << ": " << r.err;
  }
  EXPECT_EQ(run_pray("--version").exit_code, 0);
  EXPECT_EQ(run_pray("render --help").exit_code, 0);
}

// --tolerance E as the one knob (docs/accuracy.md, "The per-pixel
// tolerance"): alone it picks float, or double below float's rounding, and a
// cut-off of E / 10, and the summary line says so; stats.json reports the
// largest pixel bound reached, within E; a cut-off that would spend the whole
// budget is refused with one line.
TEST(Cli, ToleranceAloneChoosesPrecisionAndCutOff) {
  const std::string dir = test::temp_dir("cli-tolerance");
  const auto coarse = run_pray(
      "render --scene shell:8 --tf bands --backend cpu --size 32 "
      "--tolerance 1e-2 --stats " +
      dir + "/a.json");
  ASSERT_EQ(coarse.exit_code, 0) << coarse.err;
  EXPECT_NE(coarse.err.find("every pixel within 0.01: float"), std::string::npos) << coarse.err;
  EXPECT_NE(coarse.err.find("cut-off 0.001 (E/10)"), std::string::npos) << coarse.err;
  const auto a = nlohmann::json::parse(test::read_file(dir + "/a.json"));
  EXPECT_EQ(a["config"]["precision"], "float");
  EXPECT_DOUBLE_EQ(a["config"]["cutoff"].get<double>(), 1e-3);
  const double bound = a["frames"][0]["pixel_error_bound"].get<double>();
  EXPECT_GT(bound, 0);
  EXPECT_LE(bound, 1e-2);
  const auto fine = run_pray(
      "render --scene shell:8 --backend cpu --size 32 --tolerance 1e-6 "
      "--stats " +
      dir + "/b.json");
  ASSERT_EQ(fine.exit_code, 0) << fine.err;
  EXPECT_NE(fine.err.find("double, float's rounding is not under it"), std::string::npos)
      << fine.err;
  EXPECT_EQ(nlohmann::json::parse(test::read_file(dir + "/b.json"))["config"]["precision"],
            "double");
  // precision given: kept; integrator without a bound: null
  const auto given = run_pray(
      "render --scene shell:8 --backend cpu --size 32 --tolerance 1e-6 "
      "--precision float --integrator constant --quiet --stats " +
      dir + "/c.json");
  ASSERT_EQ(given.exit_code, 0) << given.err;
  const auto c = nlohmann::json::parse(test::read_file(dir + "/c.json"));
  EXPECT_EQ(c["config"]["precision"], "float");
  EXPECT_TRUE(c["frames"][0]["pixel_error_bound"].is_null());
  const auto refused =
      run_pray("render --scene shell:8 --size 32 --tolerance 1e-3 --cutoff 2e-3 --quiet");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_EQ(line_count(refused.err), 1) << refused.err;
  EXPECT_NE(refused.err.find("--cutoff"), std::string::npos) << refused.err;
}

// Device speeds in the LPT (section 4.1.2): given ones share the work by
// speed; measured ones are each device's throughput in the frame before
// (the measured cost of its tiles a millisecond, normalised to mean 1),
// blended with the speeds that frame was planned with (geometric mean,
// within [1/4, 4]: schedule.h), so a frame's shares follow the rates the
// stats report for the frames before.  PRAY_FAULT=slow@1 makes device 1
// wait as long as each tile took, so the rates differ (by how much depends
// on the machine's load, which wakes a sleeping device late: not asserted;
// under load it can run many times slower, its speed held at the bound).
TEST(Cli, DeviceWeightsGivenAndMeasured) {
  const std::string dir = test::temp_dir("cli-weights");
  auto run = [&](const std::string& weights, const std::string& env) {
    const auto r = run_pray(
        "render --scene cube:16 --size 96 --backend cpu --devices 2 --frames 4 "
        "--stride 0 --quiet --stats-tiles --device-weights " +
            weights + " --stats " + dir + "/s.json",
        env);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(test::read_file(dir + "/s.json"));
  };
  auto share_of_1 = [](const nlohmann::json& frame, const char* key) {
    double c[2] = {0, 0};
    for (const auto& t : frame["tile_list"]) c[t["device"].get<int>()] += t[key].get<double>();
    return c[1] / (c[0] + c[1]);
  };
  EXPECT_NEAR(share_of_1(run("1,3", "")["frames"].back(), "estimated_cost"), 0.75, 0.05);
  const auto j = run("measured", "PRAY_FAULT=slow@1");
  double speed[2] = {0, 0};  // what frame f was planned with (0: none yet)
  for (size_t f = 1; f < j["frames"].size(); ++f) {
    const auto& before = j["frames"][f - 1];
    double rate[2];
    for (int d = 0; d < 2; ++d) {
      double work = 0;
      for (const auto& t : before["tile_list"])
        if (t["device"] == d) work += t["measured_cost"].get<double>();
      rate[d] = work / before["devices"][size_t(d)]["render_ms"].get<double>();
    }
    const double mean = 0.5 * (rate[0] + rate[1]);
    for (int d = 0; d < 2; ++d) {
      const double now = rate[d] / mean;
      speed[d] = std::clamp(std::sqrt((speed[d] > 0 ? speed[d] : now) * now), 0.25, 4.0);
    }
    EXPECT_NEAR(share_of_1(j["frames"][f], "estimated_cost"), speed[1] / (speed[0] + speed[1]),
                0.08)
        << "frame " << f;
  }
  const auto bad = run_pray("render --scene cube:4 --backend cpu --devices 2 --device-weights 1,0");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--device-weights: speeds must be > 0"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace pray
