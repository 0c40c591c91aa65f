// The race of rendering paths (host/render/calibration): the fastest
// candidate wins, the choice is cached per key and taken from the cache,
// unbuildable candidates are left out; and from the CLI, the default run
// says what it chose and why.
#include "render/calibration.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "mesh/scenes.h"
#include "render/frame_context.h"
#include "test_support.h"

namespace pray {
namespace {

// A backend that sleeps `ms_per_render` (at least: a busy machine wakes it
// later) a render and counts one step a pixel.
class FakeBackend final : public Backend {
 public:
  FakeBackend(std::string name, double ms_per_render, int* renders)
      : name_(std::move(name)), ms_(ms_per_render), renders_(renders) {}
  std::string name() const override { return name_; }
  int device_count() const override { return 1; }
  std::string device_name(int) const override { return name_; }
  void render(const FrameContext&, const std::vector<Tile>& tiles,
              const std::vector<std::vector<int>>& device_tiles, FrameBuffers&,
              FrameCounters& counters) override {
    ++*renders_;
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(ms_));
    for (const auto& list : device_tiles)
      for (const int t : list) counters.steps += tiles[size_t(t)].pixels();
  }

 private:
  std::string name_;
  double ms_;
  int* renders_;
};

// The candidates' speeds differ by construction, whatever the load: a slow
// render sleeps longer than a timed run lasts (20 ms), so it is one render
// a run, and 80 times a fast one's sleep, which a busy machine's late
// wake-ups (a few ms) cannot bring within the race's 10%.
struct Race {
  int slow_renders = 0, fast_renders = 0, builds = 0;
  std::vector<PathCandidate> candidates() {
    return {{"slow",
             [this] {
               ++builds;
               return std::make_unique<FakeBackend>("slow", 80, &slow_renders);
             }},
            {"fast",
             [this] {
               ++builds;
               return std::make_unique<FakeBackend>("fast", 1, &fast_renders);
             }},
            {"absent", []() -> std::unique_ptr<Backend> {
               throw BackendUnavailable(BackendUnavailable::Reason::NoPlatform, "not here");
             }}};
  }
};

FrameContext context(const TetMesh& mesh, int size) {
  FrameContext ctx = make_frame_context(mesh, load_transfer_function("rainbow"), FrameSettings{});
  ctx.camera = fit_camera(mesh, {20, 30, 0}, size, size);
  return ctx;
}

class Calibration : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::temp_dir("calibration");
    ::setenv("PRAY_CACHE_DIR", dir_.c_str(), 1);
  }
  void TearDown() override { ::unsetenv("PRAY_CACHE_DIR"); }
  std::string dir_;
};

TEST_F(Calibration, TheFastestCandidateWinsAndIsCached) {
  const TetMesh mesh = build_mesh(make_scene("cube:4"));
  const FrameContext ctx = context(mesh, 64);
  Race race;
  PathChoice first = choose_path(ctx, 0, race.candidates(), true);
  EXPECT_EQ(first.chosen, "fast");
  EXPECT_EQ(first.source, "measured");
  ASSERT_TRUE(first.backend);
  EXPECT_EQ(first.backend->name(), "fast");
  ASSERT_EQ(first.rates.size(), 2u);  // "absent" left out, with why
  ASSERT_EQ(first.left_out.size(), 1u);
  EXPECT_NE(first.left_out[0].find("absent: not here"), std::string::npos);
  EXPECT_GT(first.rates[1].msteps_per_s, first.rates[0].msteps_per_s);
  EXPECT_EQ(race.slow_renders, 3);  // warm-up and two timed rounds (far apart: no more)
  // 1 ms a render of the sample: a timed run renders it again until 20 ms
  // have passed, so no run is timed at the scheduler's grain
  EXPECT_GE(race.fast_renders, 1 + 2 * 3);
  // a render (it sleeps 1 ms at least), not a run (20 ms at least)
  EXPECT_GE(first.rates[1].ms, 1.0);
  EXPECT_LT(first.rates[1].ms, 20.0);
  const auto cache = nlohmann::json::parse(test::read_file(calibration_cache_path()));
  EXPECT_EQ(cache[first.key]["chosen"], "fast");

  Race again;
  const PathChoice cached = choose_path(ctx, 0, again.candidates(), true);
  EXPECT_EQ(cached.chosen, "fast");
  EXPECT_EQ(cached.source, "cached");
  EXPECT_EQ(again.builds, 1);  // only the winner built, nothing raced
  EXPECT_EQ(again.slow_renders + again.fast_renders, 0);
  EXPECT_EQ(cached.rates.size(), 2u);  // the cached race's rates

  Race fresh;  // --calibrate: race again
  EXPECT_EQ(choose_path(ctx, 0, fresh.candidates(), false).source, "measured");
  EXPECT_EQ(fresh.slow_renders, 3);
}

TEST_F(Calibration, TheKeyHoldsWhatSelectsTheKernels) {
  const TetMesh mesh = build_mesh(make_scene("cube:4"));
  FrameContext ctx = context(mesh, 64);
  const std::string base = calibration_key(ctx, 0);
  EXPECT_NE(base, calibration_key(ctx, 2));
  ctx.precision = Precision::Double;
  EXPECT_NE(base, calibration_key(ctx, 0));
  ctx = context(mesh, 64);
  ctx.integrator.kind = PRAY_INTEGRATOR_LINEAR;
  EXPECT_NE(base, calibration_key(ctx, 0));
  ctx = context(mesh, 64);
  ctx.camera.perspective = true;  // a divide a step: the ranking may change
  EXPECT_NE(base, calibration_key(ctx, 0));
  ctx = context(mesh, 64);
  TetMesh cells = mesh;  // cell data leaves the lanes kernels out
  cells.tet_scalar.assign(cells.tets.size(), 0.5f);
  ctx.mesh = &cells;
  EXPECT_NE(base, calibration_key(ctx, 0));
  ctx = context(mesh, 64);
  EXPECT_EQ(base, calibration_key(ctx, 0));
  // the size of the work: a race on a test's small frame (launch costs
  // decide it) is not taken for a large one (the rate of steps decides)
  EXPECT_EQ(base, calibration_key(context(mesh, 70), 0));   // the same class
  EXPECT_NE(base, calibration_key(context(mesh, 128), 0));  // twice the side
  EXPECT_NE(base, calibration_key(context(mesh, 1024), 0));
  const TetMesh finer = build_mesh(make_scene("cube:8"));  // 8x the tets
  EXPECT_NE(base, calibration_key(context(finer, 64), 0));
  // a cache entry for another key is not taken
  Race race;
  choose_path(ctx, 0, race.candidates(), true);
  ctx.traversal = PRAY_TRAVERSAL_PLANE;
  Race other;
  EXPECT_EQ(choose_path(ctx, 0, other.candidates(), true).source, "measured");
}

TEST_F(Calibration, ADamagedCacheIsRacedAgain) {
  test::write_file(calibration_cache_path(), "{ not json");
  const TetMesh mesh = build_mesh(make_scene("cube:4"));
  Race race;
  EXPECT_EQ(choose_path(context(mesh, 64), 0, race.candidates(), true).chosen, "fast");
  EXPECT_NO_THROW(nlohmann::json::parse(test::read_file(calibration_cache_path())));
}

// An entry of the wrong JSON type ended every later run with exit 1 and a
// raw "[json.exception.type_error.306]".  Every field is checked: a bad
// entry is raced again and rewritten.
TEST_F(Calibration, AnEntryOfTheWrongShapeIsRacedAgainAndRewritten) {
  const TetMesh mesh = build_mesh(make_scene("cube:4"));
  const FrameContext ctx = context(mesh, 64);
  const std::string key = calibration_key(ctx, 0);
  for (const char* bad :
       {"[]", "5", "{\"chosen\": 5}", "{\"chosen\": \"fast\", \"rates\": \"x\"}",
        "{\"chosen\": \"fast\", \"rates\": [{\"name\": 1, \"msteps_per_s\": 1, \"ms\": 1}]}",
        "{\"chosen\": \"fast\", \"rates\": [{\"name\": \"fast\", \"msteps_per_s\": \"1\", "
        "\"ms\": 1}]}",
        "{\"chosen\": \"fast\", \"rates\": [7]}"}) {
    SCOPED_TRACE(bad);
    nlohmann::json planted = nlohmann::json::parse("{\"other\": " + std::string(bad) + "}");
    planted[key] = nlohmann::json::parse(bad);
    test::write_file(calibration_cache_path(), planted.dump());
    Race race;
    PathChoice choice;
    ASSERT_NO_THROW(choice = choose_path(ctx, 0, race.candidates(), true));
    EXPECT_EQ(choice.source, "measured");
    EXPECT_EQ(choice.chosen, "fast");
    const auto cache = nlohmann::json::parse(test::read_file(calibration_cache_path()));
    EXPECT_EQ(cache[key]["chosen"], "fast");
    EXPECT_FALSE(cache.contains("other"));  // the damaged entries are dropped
  }
}

// A FIFO in place of the cache file hung pray at its open.  Only a regular
// file is read (O_NONBLOCK, O_NOFOLLOW, fstat).
TEST_F(Calibration, AFifoOrADeviceInPlaceOfTheCacheIsNotRead) {
  const std::string path = calibration_cache_path();
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::alarm(20);  // a hang ends the child with SIGALRM
    const TetMesh mesh = build_mesh(make_scene("cube:4"));
    Race race;
    const PathChoice c = choose_path(context(mesh, 64), 0, race.candidates(), true);
    _exit(c.source == "measured" ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status)) << "signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), 0);
  struct stat st {};
  ASSERT_EQ(::lstat(path.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));  // left alone, not written through or over
}

// The cache was written to `pray-paths.json.tmp-<pid>` by a truncating open
// that followed a planted symlink: with PRAY_CACHE_DIR shared, another
// user's link overwrote a victim file.  The temporary file is created
// exclusively, and a folder others can write is not used.
TEST_F(Calibration, TheCacheIsWrittenExclusivelyInAPrivateFolder) {
  const std::string victim = test::write_file(dir_ + "/victim", "keep me");
  const std::string path = calibration_cache_path();
  const std::string pid = std::to_string(::getpid());
  std::filesystem::create_symlink(victim, path + ".tmp-" + pid);
  for (int n = 1; n <= 64; ++n)
    std::filesystem::create_symlink(victim, path + ".tmp-" + pid + "-" + std::to_string(n));
  const TetMesh mesh = build_mesh(make_scene("cube:4"));
  Race race;
  EXPECT_EQ(choose_path(context(mesh, 64), 0, race.candidates(), true).source, "measured");
  EXPECT_EQ(test::read_file(victim), "keep me");
  EXPECT_NO_THROW(nlohmann::json::parse(test::read_file(path)));

  const std::string shared = dir_ + "/shared";
  std::filesystem::create_directory(shared);
  ::chmod(shared.c_str(), 0777);
  ::setenv("PRAY_CACHE_DIR", shared.c_str(), 1);
  Race again;
  EXPECT_EQ(choose_path(context(mesh, 64), 0, again.candidates(), true).source, "measured");
  EXPECT_TRUE(std::filesystem::is_empty(shared));
}

TEST(CalibrationSample, CentralSixteenthOfTheFrame) {
  for (const int size : {64, 100, 512, 7}) {
    const auto sample = calibration_sample(size, size);
    int64_t pixels = 0;
    for (const Tile& t : sample) {
      pixels += t.pixels();
      EXPECT_GE(t.x0, 0);
      EXPECT_LE(t.x1, size);
    }
    EXPECT_GT(pixels, 0) << size;
    if (size >= 64) {
      EXPECT_NEAR(double(pixels) / (size * size), 1.0 / 16, 0.02) << size;
    }
  }
}

TEST(CalibrationCli, TheDefaultRunSaysWhatItChoseAndWhy) {
  const std::string dir = test::temp_dir("cli-path");
  const std::string env = "PRAY_CACHE_DIR=" + dir;
  const std::string args = "render --scene cube:8 --size 64 --quiet --stats " + dir;
  const auto r = test::run_pray(args + "/a.json", env);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto a = nlohmann::json::parse(test::read_file(dir + "/a.json"))["config"]["path"];
  // A build without OpenCL has the cpu backend alone: nothing to race.
  const bool raced = a["rates"].size() > 1;
  EXPECT_EQ(a["source"], raced ? "measured" : "only candidate");
  if (!raced) {
    EXPECT_EQ(a["chosen"], "cpu");
  }
  double best = 0;
  std::string fastest;
  for (const auto& rate : a["rates"])
    if (rate["msteps_per_s"].get<double>() > best)
      best = rate["msteps_per_s"], fastest = rate["name"];
  if (raced) {
    EXPECT_EQ(a["chosen"], fastest);
  }
  const auto second = test::run_pray(args + "/b.json", env);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  const auto b = nlohmann::json::parse(test::read_file(dir + "/b.json"))["config"]["path"];
  EXPECT_EQ(b["source"], raced ? "cached" : "only candidate");
  EXPECT_EQ(b["chosen"], a["chosen"]);
  const auto third = test::run_pray(args + "/c.json --calibrate", env);
  ASSERT_EQ(third.exit_code, 0) << third.err;
  EXPECT_EQ(nlohmann::json::parse(test::read_file(dir + "/c.json"))["config"]["path"]["source"],
            raced ? "measured" : "only candidate");
  // asked for: no race
  const auto asked = test::run_pray(args + "/d.json --backend cpu", env);
  ASSERT_EQ(asked.exit_code, 0) << asked.err;
  const auto d = nlohmann::json::parse(test::read_file(dir + "/d.json"))["config"]["path"];
  EXPECT_EQ(d["chosen"], "cpu");
  EXPECT_EQ(d["source"], "asked");
  // a variant belongs to opencl
  const auto bad = test::run_pray("render --scene cube:4 --backend cpu --variant ray --quiet", env);
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("--variant ray"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace pray
