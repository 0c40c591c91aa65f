// Cluster mode under mpirun: the image does not depend on ranks or devices;
// ranks without tiles, broadcast meshes, time series, failing and hanging
// ranks.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/image.h"
#include "test_support.h"
#include "vtu_fixture.h"

namespace pray {
namespace {

std::string mpirun(int np) {
  const char* exe = std::getenv("PRAY_MPIEXEC");
  return std::string(exe ? exe : "mpirun") + " --oversubscribe -np " + std::to_string(np) + " ";
}
std::string pray_bin() {
  const char* b = std::getenv("PRAY_BINARY");
  return b ? b : "pray";
}

struct ShellRun {
  int exit_code;
  std::string err;
  double seconds;
};
ShellRun sh(const std::string& cmd) {
  const std::string dir = test::temp_dir("mpi-sh");
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system((cmd + " >" + dir + "/out 2>" + dir + "/err").c_str());
  ShellRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.err = test::read_file(dir + "/err");
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

void expect_same_images(const std::string& a, const std::string& b, const std::string& what) {
  const Image ia = read_image(a), ib = read_image(b);
  ASSERT_EQ(ia.width, ib.width) << what;
  EXPECT_TRUE(ia.rgba == ib.rgba) << what << ": " << a << " vs " << b;
}

// -np 1, 2, 3 with --devices 1 and 2: bit-identical images, single frames
// and 5-frame paths, on cube, shell and post.
TEST(Mpi, ImagesDoNotDependOnRanksOrDevices) {
  const std::string dir = test::temp_dir("mpi-same");
  for (const char* scene : {"cube:12", "shell:16", "post:10"}) {
    const std::string common =
        " render --scene " + std::string(scene) +
        " --size 72 --backend cpu --frames 5 --stride 7 --rotate 10,20,0 --quiet";
    const std::string ref = dir + "/ref_%04d.exr";
    ASSERT_EQ(sh(pray_bin() + common + " --devices 1 --out " + ref).exit_code, 0);
    for (int np : {1, 2, 3})
      for (int dev : {1, 2}) {
        const std::string out =
            dir + "/np" + std::to_string(np) + "d" + std::to_string(dev) + "_%04d.exr";
        const ShellRun r = sh(mpirun(np) + pray_bin() + common + " --devices " +
                              std::to_string(dev) + " --out " + out);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        for (int f = 0; f < 5; ++f) {
          char suffix[16];
          std::snprintf(suffix, sizeof suffix, "_%04d.exr", f);
          const std::string want = dir + "/ref" + suffix;
          const std::string got =
              dir + "/np" + std::to_string(np) + "d" + std::to_string(dev) + suffix;
          expect_same_images(
              want, got,
              std::string(scene) + " np " + std::to_string(np) + " devices " + std::to_string(dev));
        }
      }
  }
}

// An explicit camera, perspective, parallel and the eye inside
// the volume, orbiting over 3 frames: the leaders render the master's camera
// (and clip by its near plane), bitwise the one-process image; with the
// camera left out of the plan they would fit their own.
TEST(Mpi, ExplicitCamerasDoNotDependOnRanks) {
  const std::string dir = test::temp_dir("mpi-camera");
  for (const char* view : {"--camera-position 1.5,1.2,3.4 --camera-view-angle 35",
                           "--camera-position 1.5,1.2,3.4 --camera-parallel-scale 1.2",
                           "--camera-position 0.05,0.02,0.1 --camera-focal-point 0.6,0.3,-0.4 "
                           "--camera-view-angle 70"}) {
    const std::string common = " render --scene shell:12 --size 64 --backend cpu --frames 3 " +
                               std::string(view) + " --stride 20 --quiet";
    ASSERT_EQ(sh(pray_bin() + common + " --out " + dir + "/one_%04d.exr").exit_code, 0);
    const ShellRun r = sh(mpirun(3) + pray_bin() + common + " --out " + dir + "/three_%04d.exr");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* f : {"_0000.exr", "_0002.exr"})
      expect_same_images(dir + "/one" + f, dir + "/three" + f, std::string(view) + f);
  }
}

TEST(Mpi, EightBitOutputAndOpenclAreIdenticalToo) {
  const std::string dir = test::temp_dir("mpi-png");
  const std::string common =
      " render --scene shell:12 --size 64 --frames 2 --quiet --background 0.2,0.3,0.4";
  ASSERT_EQ(sh(pray_bin() + common + " --backend cpu --out " + dir + "/a_%04d.png").exit_code, 0);
  ASSERT_EQ(
      sh(mpirun(3) + pray_bin() + common + " --backend cpu --out " + dir + "/b_%04d.png").exit_code,
      0);
  expect_same_images(dir + "/a_0001.png", dir + "/b_0001.png", "png");
  ASSERT_EQ(sh(pray_bin() + common + " --backend opencl --out " + dir + "/c_%04d.exr").exit_code,
            0);
  const ShellRun r = sh(mpirun(2) + pray_bin() + common + " --backend opencl --devices 1 --out " +
                        dir + "/d_%04d.exr");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_images(dir + "/c_0001.exr", dir + "/d_0001.exr", "opencl");
}

TEST(Mpi, HalfExrPayloadsAreLossless) {
  const std::string dir = test::temp_dir("mpi-half");
  const std::string common = " render --scene post:8 --size 64 --backend cpu --half --quiet --out ";
  ASSERT_EQ(sh(pray_bin() + common + dir + "/a.exr").exit_code, 0);
  const ShellRun r =
      sh(mpirun(3) + pray_bin() + common + dir + "/b.exr --stats " + dir + "/s.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_images(dir + "/a.exr", dir + "/b.exr", "half EXR through half spans");
}

TEST(Mpi, RanksWithoutTilesStillTakePart) {
  const std::string dir = test::temp_dir("mpi-idle");
  const std::string common =
      " render --scene cube:6 --size 40 --backend cpu --tiles regular:1 --quiet";
  ASSERT_EQ(sh(pray_bin() + common + " --out " + dir + "/a.exr").exit_code, 0);
  const ShellRun r =
      sh(mpirun(3) + pray_bin() + common + " --out " + dir + "/b.exr --stats " + dir + "/s.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_images(dir + "/a.exr", dir + "/b.exr", "one tile, three ranks");
}

TEST(Mpi, MeshUnreadableOnOtherRanksIsBroadcast) {
  const std::string dir = test::temp_dir("mpi-bcast");
  const std::string mesh = dir + "/m.off";
  test::write_file(mesh, "5 2\n0 0 0 0\n1 0 0 1\n0 1 0 2\n0 0 1 3\n1 1 1 4\n0 1 2 3\n1 2 3 4\n");
  const std::string common = " render --size 32 --backend cpu --quiet --out ";
  ASSERT_EQ(sh(pray_bin() + common + dir + "/a.exr --mesh " + mesh).exit_code, 0);
  // MPMD: rank 1 is given a path it cannot read, so rank 0 broadcasts.
  const ShellRun r =
      sh(mpirun(1) + pray_bin() + common + dir + "/b.exr --mesh " + mesh + " : -np 1 " +
         pray_bin() + common + dir + "/b.exr --mesh " + dir + "/not-there.off");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_images(dir + "/a.exr", dir + "/b.exr", "broadcast mesh");
}

TEST(Mpi, ABadMeshOnOneRankStopsTheJobNamingTheRank) {
  const std::string dir = test::temp_dir("mpi-bad");
  const std::string good =
      test::write_file(dir + "/g.off", "4 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 1 2 3\n");
  const std::string bad =
      test::write_file(dir + "/b.off", "4 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 1 2 9\n");
  const ShellRun r = sh(mpirun(1) + pray_bin() + " render --size 16 --backend cpu --mesh " + good +
                        " : -np 1 " + pray_bin() + " render --size 16 --backend cpu --mesh " + bad);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("rank 1:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("out of range"), std::string::npos) << r.err;
}

TEST(Mpi, ARankThatThrowsEndsTheJobWithAMessage) {
  const ShellRun r = sh("PRAY_FAULT=throw@1:1 " + mpirun(3) + pray_bin() +
                        " render --scene cube:8 --size 48 --backend cpu --frames 4 --quiet");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_LT(r.seconds, 30);
  EXPECT_NE(r.err.find("rank 1: injected fault"), std::string::npos) << r.err;
}

TEST(Mpi, ARankThatDiesEndsTheJob) {
  const ShellRun r = sh("PRAY_FAULT=exit@2 " + mpirun(3) + pray_bin() +
                        " render --scene cube:8 --size 48 --backend cpu --frames 2 --quiet");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_LT(r.seconds, 30);
}

TEST(Mpi, AHungRankTimesOut) {
  const ShellRun r = sh("PRAY_FAULT=hang@1 " + mpirun(2) + pray_bin() +
                        " render --scene cube:8 --size 48 --backend cpu --quiet --timeout 3");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_LT(r.seconds, 30);
  EXPECT_NE(r.err.find("no sub-image after 3 s"), std::string::npos) << r.err;
}

// A second result from one rank is never taken for another rank's (with
// three ranks, rank 2's tiles would stay black, or the job hang in
// MPI_Finalize).  The master takes each rank's result once per frame, from
// its MPI sender: the copy is an error naming rank 1, in frame 0 or as
// frame 0's in frame 1.
TEST(Mpi, ARankThatSendsTwoResultsEndsTheJobNamingIt) {
  const std::string dir = test::temp_dir("mpi-resend");
  const ShellRun r = sh("PRAY_FAULT=resend@1:0 timeout 120 " + mpirun(3) + pray_bin() +
                        " render --scene cube:8 --size 48 --backend cpu --quiet --timeout 20 "
                        "--frames 2 --out " +
                        dir + "/a_%d.exr");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_LT(r.seconds, 30);
  const bool in_frame = r.err.find("rank 1 sent a second result for frame 0") != std::string::npos;
  const bool next = r.err.find("rank 1 sent frame 0 during frame 1") != std::string::npos;
  EXPECT_TRUE(in_frame || next) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/a_1.exr"));
}

// Messages go in chunks of at most 2^30 bytes (MPI counts are int: a 16384^2
// float sub-image is 4 GiB).  With 1000-byte chunks forced, plans, results
// and the broadcast mesh cross in many messages, and the image is the same.
TEST(Mpi, MessagesInSmallChunksGiveTheSameImage) {
  const std::string dir = test::temp_dir("mpi-chunks");
  const std::string mesh = test::write_file(dir + "/m.off", test::slabs_off(3));
  const std::string common = " render --size 64 --backend cpu --quiet --frames 2 --out ";
  ASSERT_EQ(sh(pray_bin() + common + dir + "/a_%d.exr --mesh " + mesh).exit_code, 0);
  // MPMD: rank 1 cannot read the mesh, so it is broadcast (in chunks too)
  const ShellRun r = sh("PRAY_MPI_CHUNK_BYTES=1000 " + mpirun(1) + pray_bin() + common + dir +
                        "/b_%d.exr --stats " + dir + "/s.json --mesh " + mesh + " : -np 1 " +
                        pray_bin() + common + dir + "/b_%d.exr --mesh " + dir + "/not-there.off");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"_0.exr", "_1.exr"})
    expect_same_images(dir + "/a" + f, dir + "/b" + f, std::string("chunked ") + f);
  const auto j = nlohmann::json::parse(test::read_file(dir + "/s.json"));
  const int64_t bytes = j["frames"][0]["message_bytes"].get<int64_t>();
  EXPECT_GT(bytes, 3000);
  EXPECT_GE(j["frames"][0]["message_chunks"].get<int64_t>(), bytes / 1000);
}

// Under MPI the integration's counts covered rank 0 only (the master summed
// five counters field by field; the piece counts never left the ranks).
// Every count of np 1 and np 2 is the same.
TEST(Mpi, CountersOfEveryRankAreSummed) {
  const std::string dir = test::temp_dir("mpi-counters");
  const std::string common =
      " render --scene shell:12 --size 64 --backend cpu --integrator auto --quiet --stats ";
  ASSERT_EQ(sh(pray_bin() + common + dir + "/one.json").exit_code, 0);
  const ShellRun r = sh(mpirun(2) + pray_bin() + common + dir + "/two.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto one = nlohmann::json::parse(test::read_file(dir + "/one.json"))["frames"][0];
  const auto two = nlohmann::json::parse(test::read_file(dir + "/two.json"))["frames"][0];
  for (const char* key :
       {"rays", "steps", "lost_rays", "degenerate_rays", "terminated_rays", "entries"})
    EXPECT_EQ(one[key], two[key]) << key;
  EXPECT_GT(one["integration"]["exact_pieces"].get<int64_t>() +
                one["integration"]["midpoint_pieces"].get<int64_t>(),
            0);
  EXPECT_EQ(one["integration"], two["integration"]);
}

// The master merges the leaders' sub-images while its own tiles render, and
// every rank reports its wait, render, encode and send times (Table 5.12's
// split) and its pixels with a ray.  A master slowed on purpose (late@0)
// merges both leaders' results before its own tiles are done; before the
// overlap it merged none.  A slowed leader (late@2) makes the others wait
// for it, and the images stay the same.
TEST(Mpi, TheMasterMergesWhileItRendersAndRanksReportTheirWaits) {
  const std::string dir = test::temp_dir("mpi-overlap");
  const std::string common =
      " render --scene shell:12 --size 96 --backend cpu --devices 1 --frames 3 --quiet";
  ASSERT_EQ(sh(pray_bin() + common + " --out " + dir + "/ref_%d.exr").exit_code, 0);
  struct Case {
    const char* fault;
    const char* name;
  };
  for (const Case c : {Case{"late@0", "master"}, Case{"late@2", "leader"}}) {
    const std::string out = dir + "/" + c.name + "_%d.exr", stats = dir + "/" + c.name + ".json";
    const ShellRun r = sh(std::string("PRAY_FAULT=") + c.fault + " " + mpirun(3) + pray_bin() +
                          common + " --out " + out + " --stats " + stats);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (int f = 0; f < 3; ++f)
      expect_same_images(dir + "/ref_" + std::to_string(f) + ".exr",
                         dir + "/" + c.name + "_" + std::to_string(f) + ".exr", c.name);
    const auto frames = nlohmann::json::parse(test::read_file(stats))["frames"];
    ASSERT_EQ(frames.size(), 3u);
    for (const auto& fr : frames) {
      ASSERT_EQ(fr["ranks"].size(), 3u) << c.name;
      int64_t rays = 0;  // each rank's pixels with a ray: the frame's, shared out
      for (const auto& rank : fr["ranks"]) {
        for (const char* k : {"wait_ms", "render_ms", "encode_ms", "send_ms"})
          EXPECT_GE(rank[k].get<double>(), 0.0) << c.name << " " << k;
        EXPECT_GT(rank["rays"].get<int64_t>(), 0) << c.name;
        rays += rank["rays"].get<int64_t>();
      }
      EXPECT_EQ(rays, fr["rays"].get<int64_t>()) << c.name;
      // Every rank slept 400 ms in its render (kInjectedDelay) or waited for one that did.
      const double slept = fr["ranks"][std::string(c.name) == "master" ? 0 : 2]["render_ms"];
      EXPECT_GE(slept, 380.0) << c.name;
      if (std::string(c.name) == "master") {
        EXPECT_EQ(fr["merged_while_rendering"].get<int>(), 2);
      } else {
        EXPECT_GE(fr["ranks"][0]["wait_ms"].get<double>(), 250.0);  // for rank 2's result
        EXPECT_LT(fr["ranks"][1]["render_ms"].get<double>(), 250.0);
      }
    }
    if (std::string(c.name) == "leader") {  // rank 1 waited for frame 1's plan while rank 2 slept
      EXPECT_GE(frames[1]["ranks"][1]["wait_ms"].get<double>(), 250.0);
    }
  }
}

// A time series under mpirun renders every frame as one process does,
// bitwise: with the files read on every rank, and with ranks that cannot
// read them sent each frame's mesh by the master (a new geometry and a
// scalars-only step both).  Ranks given a series and a single mesh stop.
TEST(Mpi, TimeSeriesFramesAreThoseOfOneProcess) {
  const std::string dir = test::temp_dir("mpi-series");
  for (int t = 0; t < 3; ++t) {  // two files of one mesh, then another mesh
    test::VtuGrid g = test::box_grid(t == 2 ? 3 : 2, test::BoxCells::Mixed);
    for (double& v : g.point_data[0].values) v *= 1 + t;
    test::write_file(dir + "/run_000" + std::to_string(t) + ".vtu",
                     test::vtu_text(g, test::VtuLayout{}));
  }
  const std::string series = " --mesh '" + dir + "/run_%04d.vtu'";
  const std::string common =
      " render --size 40 --backend cpu --devices 1 --rotate 20,30,0 --stride 10 --tiles "
      "regular:4 --quiet";
  ASSERT_EQ(sh(pray_bin() + common + series + " --out " + dir + "/a_%02d.exr").exit_code, 0);
  const ShellRun all = sh(mpirun(3) + pray_bin() + common + series + " --out " + dir +
                          "/b_%02d.exr --stats " + dir + "/b.json");
  ASSERT_EQ(all.exit_code, 0) << all.err;
  const auto j = nlohmann::json::parse(test::read_file(dir + "/b.json"));
  ASSERT_EQ(j["frames"].size(), 3u);
  EXPECT_EQ(j["frames"][1]["series"]["mesh"], "scalars only");
  EXPECT_EQ(j["frames"][2]["series"]["mesh"], "built");
  const ShellRun sent = sh(mpirun(1) + pray_bin() + common + series + " --out " + dir +
                           "/c_%02d.exr : -np 2 " + pray_bin() + common + " --mesh '" + dir +
                           "/elsewhere_%04d.vtu' --out " + dir + "/c_%02d.exr");
  ASSERT_EQ(sent.exit_code, 0) << sent.err;
  for (int f = 0; f < 3; ++f) {
    const std::string a = dir + "/a_0" + std::to_string(f) + ".exr";
    expect_same_images(a, dir + "/b_0" + std::to_string(f) + ".exr", "files read everywhere");
    expect_same_images(a, dir + "/c_0" + std::to_string(f) + ".exr", "meshes sent");
  }
  const ShellRun mixed = sh(mpirun(1) + pray_bin() + common + series + " : -np 1 " + pray_bin() +
                            common + " --mesh " + dir + "/run_0000.vtu");
  EXPECT_EQ(mixed.exit_code, 2) << mixed.err;
  EXPECT_NE(mixed.err.find("a time series on some ranks, one mesh on others"), std::string::npos)
      << mixed.err;
}

// The warped estimate under MPI is the one process's: the leaders' pixels
// bring the face their rays entered by (the depth the master warps them
// from), so 2 ranks x 2 devices plan and estimate as 1 process x 4 devices
// (the warp balances 4 devices or more).
TEST(Mpi, TheWarpedEstimateIsThatOfOneProcess) {
  const std::string dir = test::temp_dir("mpi-warp");
  const std::string common =
      " render --scene post:10 --size 64 --backend cpu --frames 3 --stride 4 --quiet";
  ASSERT_EQ(sh(pray_bin() + common + " --devices 4 --stats " + dir + "/one.json").exit_code, 0);
  const ShellRun r =
      sh(mpirun(2) + pray_bin() + common + " --devices 2 --stats " + dir + "/two.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto one = nlohmann::json::parse(test::read_file(dir + "/one.json"));
  const auto two = nlohmann::json::parse(test::read_file(dir + "/two.json"));
  for (size_t f = 1; f < 3; ++f) {
    ASSERT_TRUE(one["frames"][f]["estimate_error"].is_number());
    EXPECT_DOUBLE_EQ(two["frames"][f]["estimate_error"].get<double>(),
                     one["frames"][f]["estimate_error"].get<double>())
        << "frame " << f;
    EXPECT_EQ(two["frames"][f]["tiles"], one["frames"][f]["tiles"]) << "frame " << f;
  }
}

// --pipeline: frame k+1's plans go out while frame k renders (from frame 1
// on).  With rank 2 slowed in frame 1 (late@2:1), rank 1 waits for the
// master to merge frame 1 before it gets frame 2's plan; pipelined, it has
// that plan as soon as it has sent frame 1 and renders frame 2 while rank 2
// still sleeps.  The
// images are the same, and the estimate (frame k-1's costs, warped two
// frames) and tiles are those of one process with --pipeline.
TEST(Mpi, PipelinedLeadersStartTheNextFrameWithoutWaiting) {
  const std::string dir = test::temp_dir("mpi-pipeline");
  const std::string common =
      " render --scene shell:12 --size 96 --backend cpu --devices 1 --frames 3 --stride 4 --quiet";
  ASSERT_EQ(sh(pray_bin() + common + " --out " + dir + "/ref_%d.exr").exit_code, 0);
  for (const bool pipeline : {false, true}) {
    const std::string name = pipeline ? "pipelined" : "serial";
    const ShellRun r = sh("PRAY_FAULT=late@2:1 " + mpirun(3) + pray_bin() + common +
                          (pipeline ? " --pipeline" : "") + " --out " + dir + "/" + name +
                          "_%d.exr --stats " + dir + "/" + name + ".json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (int f = 0; f < 3; ++f)
      expect_same_images(dir + "/ref_" + std::to_string(f) + ".exr",
                         dir + "/" + name + "_" + std::to_string(f) + ".exr", name);
    const auto frames =
        nlohmann::json::parse(test::read_file(dir + "/" + name + ".json"))["frames"];
    ASSERT_EQ(frames.size(), 3u);
    EXPECT_GE(frames[1]["ranks"][2]["render_ms"].get<double>(), 380.0) << name;  // it slept
    const double waited = frames[2]["ranks"][1]["wait_ms"];  // for frame 2's plan
    if (pipeline) {
      EXPECT_LT(waited, 150.0);
    } else {
      EXPECT_GE(waited, 250.0);
    }
  }

  const std::string orbit =
      " render --scene post:10 --size 64 --backend cpu --frames 5 --stride 4 --quiet --pipeline";
  ASSERT_EQ(sh(pray_bin() + orbit + " --devices 4 --stats " + dir + "/one.json").exit_code, 0);
  const ShellRun two =
      sh(mpirun(2) + pray_bin() + orbit + " --devices 2 --stats " + dir + "/two.json");
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const auto one_frames = nlohmann::json::parse(test::read_file(dir + "/one.json"))["frames"];
  const auto two_frames = nlohmann::json::parse(test::read_file(dir + "/two.json"))["frames"];
  for (size_t f = 1; f < 5; ++f) {
    ASSERT_TRUE(one_frames[f]["estimate_error"].is_number()) << f;
    EXPECT_DOUBLE_EQ(two_frames[f]["estimate_error"].get<double>(),
                     one_frames[f]["estimate_error"].get<double>())
        << "frame " << f;
    EXPECT_EQ(two_frames[f]["tiles"], one_frames[f]["tiles"]) << "frame " << f;
  }
}

// A .pvtu readable everywhere: each rank reads its share of the piece files
// and assembles the mesh from all the shares: the image is the one process
// reads, with fewer ranks than pieces, as many, and more (a rank with none).
TEST(Mpi, PvtuPiecesReadByTheirRanksGiveTheOneProcessImage) {
  const std::string dir = test::temp_dir("mpi-pvtu");
  std::string pieces;
  for (int k = 0; k < 3; ++k) {  // three 2 x 2 x 2 slabs along x, sharing their faces
    test::VtuGrid g = test::box_grid(2, test::BoxCells::Mixed);
    for (size_t p = 0; p < g.points.size(); p += 3) g.points[p] += 2.0 * k;
    for (size_t p = 0; p < g.points.size(); p += 3)
      g.point_data[0].values[p / 3] = g.points[p] + 2 * g.points[p + 1] + 3 * g.points[p + 2];
    const std::string name = "slab_" + std::to_string(k) + ".vtu";
    test::write_file(dir + "/" + name, test::vtu_text(g, test::VtuLayout{}));
    pieces += "<Piece Source=\"" + name + "\"/>\n";
  }
  const std::string pvtu = test::write_file(
      dir + "/slabs.pvtu",
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"0.1\">\n"
      "<PUnstructuredGrid GhostLevel=\"0\">\n<PPointData><PDataArray type=\"Float64\" "
      "Name=\"f\"/></PPointData>\n<PPoints><PDataArray type=\"Float32\" "
      "NumberOfComponents=\"3\"/></PPoints>\n" +
          pieces + "</PUnstructuredGrid>\n</VTKFile>\n");
  const std::string common =
      " render --mesh " + pvtu + " --size 48 --backend cpu --devices 1 --rotate 20,30,0 --quiet";
  ASSERT_EQ(
      sh(pray_bin() + common + " --out " + dir + "/one.exr --stats " + dir + "/one.json").exit_code,
      0);
  for (const int np : {2, 3, 4}) {
    const std::string out = dir + "/np" + std::to_string(np) + ".exr";
    const ShellRun r =
        sh(mpirun(np) + pray_bin() + common + " --out " + out + " --stats " + dir + "/np.json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    expect_same_images(dir + "/one.exr", out, "np " + std::to_string(np));
    const auto a = nlohmann::json::parse(test::read_file(dir + "/one.json"));
    const auto b = nlohmann::json::parse(test::read_file(dir + "/np.json"));
    EXPECT_EQ(b["mesh"]["tets"], a["mesh"]["tets"]);
    EXPECT_EQ(b["mesh"]["vertices"], a["mesh"]["vertices"]);
  }
  // A piece one rank reads is bad: the job stops naming that rank.
  test::write_file(dir + "/slab_1.vtu", "<VTKFile type=\"UnstructuredGrid\">");
  const ShellRun bad = sh(mpirun(3) + pray_bin() + common);
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("rank 1:"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("slab_1.vtu"), std::string::npos) << bad.err;
}

// A plate with two staircase bores in decimal dimensions (0.3 mm cells from
// x = 10.1 mm) as .off text: its side faces lie a hair off pixel centres in
// double where float rounds them onto the centres (docs/algorithms.md,
// "Coverage in float and double").  Each cell a Kuhn split into 6 tets.
std::string decimal_plate_off() {
  const int nx = 20, ny = 12, nz = 2;
  auto solid = [](int i, int j) {
    for (const double cx : {5.0, 15.0}) {
      const double dx = i + 0.5 - cx, dy = j + 0.5 - 6.0;
      if (dx * dx + dy * dy < 6.25) return false;
    }
    return true;
  };
  auto id = [&](int i, int j, int k) { return i + (nx + 1) * (j + (ny + 1) * k); };
  std::string verts, tets;
  int ntets = 0;
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i)
        verts += std::to_string(10.1 + 0.3 * i) + " " + std::to_string(0.3 * j) + " " +
                 std::to_string(0.3 * k) + " " + std::to_string(0.05 * (i + j + k)) + "\n";
  const int paths[6][3] = {{1, 2, 4}, {1, 4, 2}, {2, 1, 4}, {2, 4, 1}, {4, 1, 2}, {4, 2, 1}};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (!solid(i, j)) continue;
        for (const auto& path : paths) {
          int corner = 0;
          tets += std::to_string(id(i, j, k));
          for (const int step : path) {
            corner |= step;
            tets += " " + std::to_string(
                              id(i + (corner & 1), j + (corner >> 1 & 1), k + (corner >> 2 & 1)));
          }
          tets += "\n";
          ++ntets;
        }
      }
  return std::to_string((nx + 1) * (ny + 1) * (nz + 1)) + " " + std::to_string(ntets) + "\n" +
         verts + tets;
}

// Silhouettes under np: the default (float) on 2 ranks with 2 devices each
// and regular tiles covers the reference's rays exactly, every pixel within
// the default tolerance, at the three axis-aligned views.
TEST(Mpi, SilhouettesCoverTheReferencePixelsOnAnyRanks) {
  const std::string dir = test::temp_dir("mpi-silhouette");
  const std::string mesh = test::write_file(dir + "/plate.off", decimal_plate_off());
  for (const char* rot : {"0,0,0", "90,0,0", "0,90,0"}) {
    const std::string common = " render --mesh " + mesh + " --rotate " + rot +
                               " --size 78 --density 0.7 --quiet --cull off";
    ASSERT_EQ(sh(pray_bin() + common + " --backend reference --out " + dir + "/r.exr --stats " +
                 dir + "/r.json")
                  .exit_code,
              0);
    ASSERT_EQ(sh(mpirun(2) + pray_bin() + common + " --devices 2 --tiles regular:5 --out " + dir +
                 "/m.exr --stats " + dir + "/m.json")
                  .exit_code,
              0);
    const auto r = nlohmann::json::parse(test::read_file(dir + "/r.json"));
    const auto m = nlohmann::json::parse(test::read_file(dir + "/m.json"));
    EXPECT_EQ(m["frames"][0]["rays"], r["frames"][0]["rays"]) << rot;
    const Image a = read_image(dir + "/m.exr"), b = read_image(dir + "/r.exr");
    double worst = 0;
    for (size_t i = 0; i < a.rgba.size(); ++i)
      worst = std::max(worst, double(std::fabs(a.rgba[i] - b.rgba[i])));
    EXPECT_LE(worst, 1e-3) << rot;
  }
}

}  // namespace
}  // namespace pray
