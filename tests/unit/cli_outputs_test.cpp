// What `pray render` writes, and when it must not:
// outputs that would overwrite inputs (every file the render reads: series
// members, .pvtu pieces, TetGen partners, --tf, --camera) or each other, and
// outputs that cannot be written, refused before any work; devices and
// FIFOs written in place, never replaced; failures after the first frame
// and a full disk leaving whole files only, lost rays never silent, a hung
// render ended by --timeout (and a huge one taken as no limit), names that
// are not UTF-8 in the JSON.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "app/stats.h"
#include "io/image.h"
#include "test_support.h"
#include "vtu_fixture.h"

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

// The output check compared against --mesh only: --stats a_1.vtu with a
// .pvd naming a_1.vtu turned the member into JSON (exit 0), and the same
// with a pattern's member, a .pvtu's piece and the .node of --mesh g.ele.
// Every file the render reads is an input (mesh_input_files).
TEST(CliOutputs, EveryFileTheRenderReadsIsAnInput) {
  const std::string dir = test::temp_dir("out-inputs");
  const std::string tet = test::vtu_text(test::one_tet_grid(), {});
  for (const char* name : {"/a_0.vtu", "/a_1.vtu", "/p_0.vtu", "/p_1.vtu"})
    test::write_file(dir + name, tet);
  test::write_file(dir + "/s.pvd",
                   "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\">\n<Collection>\n"
                   "<DataSet timestep=\"0\" file=\"a_0.vtu\"/>\n"
                   "<DataSet timestep=\"1\" file=\"a_1.vtu\"/>\n</Collection>\n</VTKFile>\n");
  test::write_file(dir + "/p.pvtu",
                   "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\">\n"
                   "<PUnstructuredGrid>\n<Piece Source=\"p_0.vtu\"/>\n<Piece Source=\"p_1.vtu\"/>\n"
                   "</PUnstructuredGrid>\n</VTKFile>\n");
  test::write_file(dir + "/g.node", "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n");
  test::write_file(dir + "/g.ele", "1 4 0\n0 0 1 2 3\n");
  std::string pvcc =
      "<?xml version=\"1.0\"?>\n<PVCameraConfiguration description=\"ParaView camera "
      "configuration\" version=\"1.0\">\n<Proxy group=\"views\" type=\"RenderView\" id=\"1\" "
      "servers=\"21\">\n";
  const auto property = [&](const std::string& name, const std::vector<std::string>& values) {
    pvcc += "<Property name=\"" + name + "\" id=\"1." + name + "\" number_of_elements=\"" +
            std::to_string(values.size()) + "\">";
    for (size_t i = 0; i < values.size(); ++i)
      pvcc += "<Element index=\"" + std::to_string(i) + "\" value=\"" + values[i] + "\"/>";
    pvcc += "</Property>\n";
  };
  property("CameraPosition", {"0.3", "0.3", "5"});
  property("CameraFocalPoint", {"0.3", "0.3", "0"});
  property("CameraViewUp", {"0", "1", "0"});
  property("CameraViewAngle", {"30"});
  property("CameraParallelScale", {"1"});
  property("CameraParallelProjection", {"0"});
  test::write_file(dir + "/v.pvcc", pvcc + "</Proxy>\n</PVCameraConfiguration>\n");
  const std::string base = "render --backend cpu --size 16 --quiet ";
  struct Case {
    std::string mesh, output, keep, phrase;
  };
  const Case cases[] = {
      {"s.pvd", "a_1.vtu", "a_1.vtu", "--mesh " + dir + "/s.pvd, which reads " + dir + "/a_1.vtu"},
      {"s.pvd", "s.pvd", "s.pvd", "would overwrite the input --mesh " + dir + "/s.pvd"},
      {"'a_%d.vtu'", "a_0.vtu", "a_0.vtu", "which reads " + dir + "/a_0.vtu"},
      {"p.pvtu", "p_1.vtu", "p_1.vtu",
       "--mesh " + dir + "/p.pvtu, which reads " + dir + "/p_1.vtu"},
      // both sides of a TetGen pair, whichever is given
      {"g.ele", "g.node", "g.node", "--mesh " + dir + "/g.ele, which reads " + dir + "/g.node"},
      {"g.node", "g.ele", "g.ele", "--mesh " + dir + "/g.node, which reads " + dir + "/g.ele"},
  };
  for (const auto& c : cases) {
    const std::string before = test::read_file(dir + "/" + c.keep);
    const std::string mesh =
        c.mesh[0] == '\'' ? "'" + dir + "/" + c.mesh.substr(1) : dir + "/" + c.mesh;
    const auto r = run_pray(base + "--mesh " + mesh + " --stats " + dir + "/" + c.output);
    SCOPED_TRACE(c.mesh + " --stats " + c.output);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("--stats " + dir + "/" + c.output + ": would overwrite the input"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find(c.phrase), std::string::npos)
        << "expected '" << c.phrase << "': " << r.err;
    EXPECT_EQ(test::read_file(dir + "/" + c.keep), before);
  }
  const std::string camera = test::read_file(dir + "/v.pvcc");
  const auto r = run_pray(base + "--mesh " + dir + "/g.node --camera " + dir + "/v.pvcc --stats " +
                          dir + "/v.pvcc");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("would overwrite the input --camera"), std::string::npos) << r.err;
  EXPECT_EQ(test::read_file(dir + "/v.pvcc"), camera);
}

// mknod needs root (or CAP_MKNOD): tests run as root in CI; elsewhere the
// test says why it did not run.
bool make_null_device(const std::string& path) {
  return ::mknod(path.c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0;
}

bool is_null_device(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0 && S_ISCHR(st.st_mode) && major(st.st_rdev) == 1 &&
         minor(st.st_rdev) == 3;
}

// An output that is a character device was replaced by a regular file (the
// temporary file renamed over it), as root even /dev/null.  A device or
// FIFO is written in place; a symbolic link to one is followed.  The real
// /dev/null is tried only once copies of it have held (a pray that replaces
// devices would break the machine's /dev/null, as root).
TEST(CliOutputs, DevicesAndFifosAreWrittenInPlaceNeverReplaced) {
  const std::string dir = test::temp_dir("out-devices");
  const std::string base = "render --scene cube:4 --backend cpu --size 16 --quiet ";

  // A FIFO that a reader empties: the JSON arrives through it.
  const std::string fifo = dir + "/f";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string received;
  std::thread reader([&] {
    const int fd = ::open(fifo.c_str(), O_RDONLY);
    char buf[4096];
    for (ssize_t n; fd >= 0 && (n = ::read(fd, buf, sizeof buf)) > 0;)
      received.append(buf, size_t(n));
    if (fd >= 0) ::close(fd);
  });
  const auto piped = run_pray(base + "--stats " + fifo);
  if (!piped.err.empty() || piped.exit_code != 0) {  // no writer came: release the reader
    const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    if (fd >= 0) ::close(fd);
  }
  reader.join();
  EXPECT_EQ(piped.exit_code, 0) << piped.err;
  EXPECT_NE(received.find("\"config\""), std::string::npos) << received.substr(0, 200);
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  // No reader: an error, not a wait for ever, and the FIFO stays.
  const auto unread = run_pray(base + "--stats " + fifo);
  EXPECT_EQ(unread.exit_code, 1) << unread.err;
  EXPECT_EQ(line_count(unread.err), 1) << unread.err;
  EXPECT_NE(unread.err.find("a FIFO that no process reads"), std::string::npos) << unread.err;
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));

  const std::string node = dir + "/n", image = dir + "/n.png", link = dir + "/link.json";
  if (!make_null_device(node) || !make_null_device(image))
    GTEST_SKIP() << "mknod is not permitted here (needs root or CAP_MKNOD): "
                 << std::strerror(errno)
                 << "; the FIFO was checked, copies of /dev/null could not be made";
  fs::create_symlink(node, link);
  for (const std::string& args : {"--stats " + node, "--out " + image, "--stats " + link}) {
    const auto r = run_pray(base + args);
    EXPECT_EQ(r.exit_code, 0) << args << ": " << r.err;
  }
  const bool held = is_null_device(node) && is_null_device(image);
  EXPECT_TRUE(held);
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_TRUE(is_null_device(node));
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"f", "link.json", "n", "n.png"}));
  ASSERT_TRUE(held) << "/dev/null itself not tried";
  const auto null = run_pray(base + "--stats /dev/null");
  EXPECT_EQ(null.exit_code, 0) << null.err;
  EXPECT_TRUE(is_null_device("/dev/null"));
}

// --out m.vtu/x.png (m.vtu a file) ended "filesystem error" after the whole
// render; --stats DIR and --out DIR.png failed only after rendering.  Each
// is refused at start-up: exit 2, one line.
TEST(CliOutputs, OutputsThatCannotBeWrittenAreRefusedBeforeTheFirstFrame) {
  const std::string dir = test::temp_dir("out-unwritable");
  const std::string file = test::write_file(dir + "/m.vtu", "a file");
  fs::create_directories(dir + "/d.png");
  fs::create_directories(dir + "/folder");
  struct Case {
    std::string args, phrase;
  };
  const Case cases[] = {
      {"--out " + file + "/x.png", "--out " + file + "/x.png: " + file + " is not a folder"},
      {"--out " + file + "/deeper/x.png", file + " is not a folder"},
      {"--stats " + file + "/s.json", "--stats " + file + "/s.json: " + file + " is not a folder"},
      {"--stats " + dir + "/folder", "--stats " + dir + "/folder: is a folder, not a file"},
      {"--out " + dir + "/d.png", "--out " + dir + "/d.png: is a folder, not a file"},
      {"--frames 2 --out " + dir + "/d%d.png --stats " + dir + "/s.json", ""},
  };
  fs::create_directories(dir + "/d1.png");  // the second frame's name
  for (const auto& c : cases) {
    const auto t0 = std::chrono::steady_clock::now();
    // a frame that takes seconds to render: the refusal must come first
    const auto r =
        run_pray("render --scene shell:48 --backend reference --size 512 --quiet " + c.args);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    SCOPED_TRACE(c.args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_NE(
        r.err.find(c.phrase.empty() ? "--out (frame 1) " + dir + "/d1.png: is a folder" : c.phrase),
        std::string::npos)
        << r.err;
    EXPECT_LT(s, 2.0) << "refused only after rendering";
  }
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"d.png", "d1.png", "folder", "m.vtu"}));
  EXPECT_EQ(test::read_file(file), "a file");
}

// --timeout 1e10 (or inf) failed at once: "did not finish within 1e+10 s"
// (the deadline overflowed the clock).  Huge is no limit.
TEST(CliOutputs, AHugeTimeoutIsNoLimit) {
  for (const char* t : {"1e10", "inf", "1e300"}) {
    const auto r = run_pray(std::string("render --scene cube:4 --backend cpu --size 16 --quiet "
                                        "--timeout ") +
                            t);
    EXPECT_EQ(r.exit_code, 0) << t << ": " << r.err;
    EXPECT_EQ(r.err, "") << t;
  }
}

// A pattern's width of 20 digits ended "exit 1: stoul".
TEST(CliOutputs, APatternWidthPastAnyIntegerIsOneLine) {
  const auto r =
      run_pray("render --backend cpu --size 16 --quiet --mesh 'a_%99999999999999999999d.vtu'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("the pattern's width %99999999999999999999d is more than 32 digits"),
            std::string::npos)
      << r.err;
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
