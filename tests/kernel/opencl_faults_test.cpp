// Faults of OpenCL devices (label kernel): a device failing in the middle of
// a frame has its tiles rendered again elsewhere; with none left the run
// fails and writes nothing; kernels that fail to build fall back to cpu.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "io/image.h"
#include "test_support.h"

namespace pray {
namespace {

using test::run_pray;

TEST(OpenclFaults, AFailedDeviceIsReplacedAndTheImageIsTheSame) {
  const std::string dir = test::temp_dir("clfault");
  const std::string args =
      "render --scene shell:16 --size 96 --backend opencl --devices 2 --quiet --out ";
  ASSERT_EQ(run_pray(args + dir + "/ok.exr").exit_code, 0);
  const auto r = run_pray(args + dir + "/f.exr", "PRAY_FAULT=cl@1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("failed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("rendered again on device 0"), std::string::npos) << r.err;
  EXPECT_EQ(read_image(dir + "/ok.exr").rgba, read_image(dir + "/f.exr").rgba);
}

TEST(OpenclFaults, AllDevicesFailedMeansNoImage) {
  const std::string dir = test::temp_dir("clfault-all");
  const auto r =
      run_pray("render --scene shell:16 --size 96 --backend opencl --devices 2 --quiet --out " +
                   dir + "/f.exr",
               "PRAY_FAULT=cl@*");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("every OpenCL device failed"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/f.exr"));  // not even an empty file
  EXPECT_TRUE(std::filesystem::is_empty(dir));            // nor a temporary one
}

TEST(OpenclFaults, NoPlatform) {
  // ocl-icd finds no vendor: no OpenCL platform at all.
  const std::string dir = test::temp_dir("noplat");
  const std::string env = "OCL_ICD_VENDORS=" + dir;
  const auto asked = run_pray("render --scene cube:4 --size 16 --backend opencl --quiet", env);
  EXPECT_EQ(asked.exit_code, 2) << asked.err;
  EXPECT_NE(asked.err.find("no OpenCL platform"), std::string::npos) << asked.err;
  const auto by_default =
      run_pray("render --scene cube:4 --size 16 --quiet --out " + dir + "/a.png", env);
  EXPECT_EQ(by_default.exit_code, 0) << by_default.err;
  EXPECT_NE(by_default.err.find("using the cpu backend"), std::string::npos) << by_default.err;
}

// It passed with no OpenCL platform at all ("no OpenCL platform ...; using
// the cpu backend" matched too): the platform is required, and the warning
// must be the build's.
TEST(OpenclFaults, AKernelThatFailsToBuildFallsBackToCpuWithOneWarning) {
  const std::string dir = test::temp_dir("clbuild");
  const auto platform = run_pray(
      "render --scene cube:4 --size 8 --backend opencl --quiet --stats " + dir + "/s.json");
  ASSERT_EQ(platform.exit_code, 0) << "no OpenCL platform to fail on: " << platform.err;
  const auto r = run_pray("render --scene cube:4 --size 32 --quiet --out " + dir + "/a.exr",
                          "PRAY_OPENCL_BUILD_OPTIONS=-Dfloat=no_such_type");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // one line of pray's (PoCL's compiler may print its own count of errors)
  size_t ours = 0;
  for (size_t at = 0; (at = r.err.find("pray: ", at)) != std::string::npos; ++at) ++ours;
  EXPECT_EQ(ours, 1u) << r.err;
  EXPECT_NE(r.err.find("OpenCL kernels failed to build"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("using the cpu backend"), std::string::npos) << r.err;
  EXPECT_EQ(read_image(dir + "/a.exr").width, 32);
}

// PoCL runs the kernel binaries it finds in its cache folder.  Without
// POCL_CACHE_DIR pray used <tmp>/pray-pocl-<uid> when it existed, whoever
// made it: here a symlink to a folder of "another user", which PoCL filled.
// It is refused (one warning), and the kernels are built in a fresh private
// folder instead.
TEST(OpenclFaults, AKernelCacheFolderSomeoneElseMadeIsNotUsed) {
  const std::string dir = test::temp_dir("clcache");
  const std::string attacker = dir + "/attacker";
  std::filesystem::create_directories(attacker);
  const std::string planted = dir + "/pray-pocl-" + std::to_string(::getuid());
  std::filesystem::create_directory_symlink(attacker, planted);
  const auto r =
      run_pray("render --scene cube:4 --size 16 --backend opencl --quiet",
               // no HOME to make a cache in: the shared temp folder is the candidate
               "env -u POCL_CACHE_DIR -u XDG_CACHE_HOME HOME=/dev/null/no-home TMPDIR=" + dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("kernel cache " + planted + ": a symbolic link; not used"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(std::filesystem::is_empty(attacker));
}

// Truncated files in PoCL's kernel cache (a full disk, a killed build)
// aborted every later run in PoCL (SIGABRT, exit 134, with --backend auto
// too) until the folder was deleted.  The damaged entries are removed
// before PoCL starts (one warning) and built again: the same image.
TEST(OpenclFaults, ATruncatedKernelCacheIsBuiltAgain) {
  namespace fs = std::filesystem;
  const std::string dir = test::temp_dir("clcache-cut");
  const std::string cache = dir + "/cache";
  const std::string env = "POCL_CACHE_DIR=" + cache + " PRAY_CACHE_DIR=" + dir;
  const std::string args = "render --scene cube:6 --size 32 --quiet --out " + dir + "/";
  ASSERT_EQ(run_pray(args + "whole.exr --backend opencl", env).exit_code, 0);
  for (const std::string& what : {std::string(".so"), std::string("program.bc")}) {
    int cut = 0;
    for (const auto& e : fs::recursive_directory_iterator(cache)) {
      const std::string name = e.path().filename().string();
      if (e.is_regular_file() &&
          (what == ".so" ? e.path().extension() == ".so" : name == "program.bc")) {
        fs::resize_file(e.path(), 100);
        ++cut;
      }
    }
    ASSERT_GT(cut, 0) << "no " << what << " in " << cache;
    for (const char* backend : {"opencl", "auto"}) {
      const auto r = run_pray(args + "again.exr --backend " + std::string(backend), env);
      SCOPED_TRACE(what + " cut, --backend " + backend);
      EXPECT_EQ(r.exit_code, 0) << r.err;
      if (std::string(backend) == "opencl") {
        EXPECT_NE(r.err.find("warning: kernel cache: "), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("damaged entr"), std::string::npos) << r.err;
      } else {
        EXPECT_EQ(r.err.find("kernel cache"), std::string::npos)
            << "built again already: " << r.err;
      }
      EXPECT_EQ(read_image(dir + "/whole.exr").rgba, read_image(dir + "/again.exr").rgba);
    }
  }
}

}  // namespace
}  // namespace pray
