// What `pray render` writes, and when it must not: outputs that
// would overwrite inputs or each other and bad output names refused before
// any work, failures after the first frame and a full disk leaving whole
// files only, lost rays never silent, a hung render ended by --timeout,
// names that are not UTF-8 in the JSON.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/stats.h"
#include "io/image.h"
#include "test_support.h"

namespace pray {
namespace {

namespace fs = std::filesystem;
using test::run_pray;

int line_count(const std::string& s) {
  int n = 0;
  for (const char c : s) n += c == '\n';
  return n;
}

// The names in `dir`, so that a test can say nothing else was left there.
std::vector<std::string> listing(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

const char* kTwoTets = "5 2\n0 0 0 0\n1 0 0 1\n0 1 0 2\n0 0 1 3\n1 1 1 4\n0 1 2 3\n1 2 3 4\n";

// ffmpeg refuses to overwrite its input; so does pray, before any work.
TEST(CliOutputs, AnOutputThatWouldOverwriteAnInputIsRefusedAtStartUp) {
  const std::string dir = test::temp_dir("out-in");
  const std::string mesh = test::write_file(dir + "/m.off", kTwoTets);
  const std::string tf = test::write_file(dir + "/t.tf", "0 1 1 1 1\n1 1 1 1 1\n");
  const std::string node = test::write_file(dir + "/g.node",
                                            "4 3 0 0\n0 0 0 0\n1 1 0 0\n"
                                            "2 0 1 0\n3 0 0 1\n");
  test::write_file(dir + "/g.ele", "1 4 0\n0 0 1 2 3\n");
  const std::string base = "render --backend cpu --size 16 --quiet ";
  struct Case {
    std::string args, phrase, keep;  // keep: a file that must be unchanged
  };
  const Case cases[] = {
      {"--mesh " + mesh + " --stats " + mesh, "--stats " + mesh + ": would overwrite the input",
       mesh},
      {"--mesh " + mesh + " --out " + dir + "/../" + fs::path(dir).filename().string() +
           "/m.off.png --stats " + dir + "/./m.off",
       "would overwrite the input --mesh", mesh},
      {"--mesh " + mesh + " --tf " + tf + " --stats " + tf, "would overwrite the input --tf", tf},
      {"--mesh " + node + " --stats " + dir + "/g.ele", "would overwrite the input --mesh",
       dir + "/g.ele"},
      {"--mesh " + mesh + " --out " + dir + "/a.png --stats " + dir + "/a.png",
       "--stats " + dir + "/a.png: names the same file as --out", ""},
      {"--mesh " + mesh + " --frames 3 --out " + dir + "/f_%d.png --stats " + dir + "/f_2.png",
       "names the same file as --out (frame 2)", ""},
  };
  for (const auto& c : cases) {
    const std::string before = c.keep.empty() ? "" : test::read_file(c.keep);
    const auto r = run_pray(base + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(c.phrase), std::string::npos)
        << "expected '" << c.phrase << "': " << r.err;
    if (!c.keep.empty()) {
      EXPECT_EQ(test::read_file(c.keep), before) << c.args;
    }
  }
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"g.ele", "g.node", "m.off", "t.tf"}));
}

// --out x.jpg rendered every frame and then failed to write it (exit 1);
// the extension and the frame pattern are checked first.
TEST(CliOutputs, BadOutputNamesAreRefusedBeforeTheFirstFrame) {
  const std::string dir = test::temp_dir("out-names");
  for (const auto& [out, phrase] : std::vector<std::pair<std::string, std::string>>{
           {"x.jpg", "unknown extension \".jpg\" (supported: .exr, .png, .ppm)"},
           {"x", "no file extension"},
           {"f_%s.png", "bad frame name pattern"},
           {"f_%d_%d.png", "more than one frame-number conversion"}}) {
    const auto t0 = std::chrono::steady_clock::now();
    // a frame that takes seconds to render: the refusal must come first
    const auto r = run_pray(
        "render --scene shell:48 --backend reference --size 512 --frames 2 "
        "--quiet --out " +
        dir + "/" + out);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.exit_code, 2) << out << ": " << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("--out " + dir + "/" + out), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(phrase), std::string::npos) << r.err;
    EXPECT_LT(s, 2.0) << out << ": refused only after rendering";
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

// The folder of each frame's expanded name is created, not one named after
// the pattern.
TEST(CliOutputs, APatternMayNumberFolders) {
  const std::string dir = test::temp_dir("out-dirs");
  const auto r =
      run_pray("render --scene cube:4 --backend cpu --size 16 --frames 2 --quiet --out " + dir +
               "/run_%02d/f.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_image(dir + "/run_00/f.png").width, 16);
  EXPECT_EQ(read_image(dir + "/run_01/f.png").width, 16);
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"run_00", "run_01"}));
}

// A failure in frame 1 of an animation: frame 0 was written whole and stays;
// frame 1 and stats.json are not written at all; no temporary file is left.
TEST(CliOutputs, AFailureAfterTheFirstFrameLeavesOnlyWholeFiles) {
  const std::string dir = test::temp_dir("out-late");
  const auto r =
      run_pray("render --scene cube:6 --backend cpu --size 24 --frames 3 --quiet --out " + dir +
                   "/f_%d.png --stats " + dir + "/s.json",
               "PRAY_FAULT=throw@0:1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("injected fault"), std::string::npos) << r.err;
  EXPECT_EQ(listing(dir), std::vector<std::string>{"f_0.png"});
  EXPECT_EQ(read_image(dir + "/f_0.png").width, 24);
}

// A full disk (here RLIMIT_FSIZE, the shell's ulimit -f, with SIGXFSZ
// ignored so that writes fail with EFBIG): every write and the close of
// stats.json are checked, so the run fails with one line and no truncated
// file is renamed into place.
TEST(CliOutputs, AFullDiskIsAnErrorNotATruncatedFile) {
  const std::string dir = test::temp_dir("out-full");
  const char* bin = std::getenv("PRAY_BINARY");
  ASSERT_NE(bin, nullptr);
  for (const std::string& out :
       {std::string("--stats ") + dir + "/s.json", std::string("--out ") + dir + "/a.ppm"}) {
    const std::string cmd = "trap '' XFSZ; ulimit -f 1; exec " + std::string(bin) +
                            " render --scene cube:6 --backend cpu --size 64 --quiet " + out;
    const std::string quoted = "bash -c \"" + cmd + "\" 2>" + dir + "/err";
    const int status = std::system(quoted.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    const std::string err = test::read_file(dir + "/err");
    EXPECT_EQ(WEXITSTATUS(status), 1) << out << ": " << err;
    EXPECT_EQ(line_count(err), 1) << err;
    EXPECT_NE(err.find("File too large"), std::string::npos) << err;
    fs::remove(dir + "/err");
    EXPECT_TRUE(fs::is_empty(dir)) << out << ": something was left";
  }
}

// write_json wrote `<path>.tmp-<pid>` with a truncating open that followed
// symlinks (one planted there replaced another file), and never checked the
// close: the last buffered bytes failing at close (a full disk, here a file
// size limit) renamed a short file into place and returned normally.
TEST(CliOutputs, StatsAreWrittenExclusivelyAndEveryStepIsChecked) {
  const std::string dir = test::temp_dir("out-json");
  const std::string victim = test::write_file(dir + "/victim", "keep me");
  const std::string path = dir + "/s.json";
  fs::create_symlink(victim, path + ".tmp-" + std::to_string(::getpid()));
  for (int n = 1; n <= 8; ++n)
    fs::create_symlink(victim,
                       path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(n));
  write_json(path, nlohmann::json{{"a", 1}});
  EXPECT_EQ(test::read_file(victim), "keep me");
  EXPECT_EQ(nlohmann::json::parse(test::read_file(path))["a"], 1);

  // 1024 bytes of JSON and its newline under a 1024-byte file size limit:
  // the newline fails only when the file is flushed and closed.
  nlohmann::json j{{"k", ""}};
  j["k"] = std::string(1024 - j.dump(2).size(), 'x');
  ASSERT_EQ(j.dump(2).size(), 1024u);
  const std::string full = dir + "/full.json";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{1024, 1024};
    if (setrlimit(RLIMIT_FSIZE, &limit) != 0) _exit(10);
    try {
      write_json(full, j);
    } catch (const std::runtime_error& e) {
      _exit(std::string(e.what()).find("File too large") != std::string::npos ? 0 : 11);
    }
    _exit(12);  // returned as if written
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_FALSE(fs::exists(full));
}

// Lost rays were an info line (hidden by --quiet) and exit 0.  Now a
// warning always, and --strict ends the run before the frame is written.
TEST(CliOutputs, LostRaysAreNeverSilent) {
  const std::string dir = test::temp_dir("out-lost");
  const std::string args = "render --scene cube:8 --backend cpu --size 32 --quiet --step-cap 2 ";
  const auto quiet = run_pray(args + "--out " + dir + "/a.png");
  EXPECT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(line_count(quiet.err), 1) << quiet.err;
  EXPECT_NE(quiet.err.find("warning: frame 0: "), std::string::npos) << quiet.err;
  EXPECT_NE(quiet.err.find("lost ray"), std::string::npos) << quiet.err;
  const auto strict = run_pray(args + "--strict --out " + dir + "/b.png");
  EXPECT_EQ(strict.exit_code, 1) << strict.err;
  EXPECT_NE(strict.err.find("(--strict)"), std::string::npos) << strict.err;
  EXPECT_FALSE(fs::exists(dir + "/b.png"));
  const auto clean = run_pray("render --scene cube:8 --backend cpu --size 32 --quiet --strict");
  EXPECT_EQ(clean.exit_code, 0) << clean.err;
  EXPECT_EQ(clean.err, "");
}

// One process had no watchdog: a device whose queue hangs hung the run.
// A render that does not return within --timeout ends it (exit 1, one line).
TEST(CliOutputs, ARenderThatHangsEndsAfterTheTimeout) {
  const std::string dir = test::temp_dir("out-hang");
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = run_pray(
      "render --scene cube:6 --backend cpu --size 24 --frames 3 --quiet "
      "--timeout 2 --out " +
          dir + "/f_%d.png",
      "PRAY_FAULT=hang@0:1");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("frame 1: the render did not finish within 2 s"), std::string::npos)
      << r.err;
  EXPECT_LT(s, 20);
  EXPECT_EQ(listing(dir), std::vector<std::string>{"f_0.png"});
}

// A VTK array name is percent-decoded: %FF is a byte that is not UTF-8, and
// the JSON writer threw "[json.exception.type_error.316] invalid UTF-8 byte"
// with no file name.  It is written as the text \xff.
TEST(CliOutputs, NamesThatAreNotUtf8AreEscapedInTheJson) {
  const std::string dir = test::temp_dir("out-utf8");
  const std::string mesh =
      test::write_file(dir + "/m.vtk",
                       "# vtk DataFile Version 4.2\nx\nASCII\nDATASET UNSTRUCTURED_GRID\n"
                       "POINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\nCELLS 1 5\n4 0 1 2 3\n"
                       "CELL_TYPES 1\n10\nPOINT_DATA 4\nSCALARS s%FF float\nLOOKUP_TABLE "
                       "default\n0 1 2 3\n");
  const auto info = run_pray("info " + mesh);
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_EQ(nlohmann::json::parse(info.out)["field"], "s\\xff");
  const auto r = run_pray("render --backend cpu --size 16 --quiet --mesh " + mesh + " --stats " +
                          dir + "/s.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(test::read_file(dir + "/s.json"))["mesh"]["field"], "s\\xff");
}

}  // namespace
}  // namespace pray
