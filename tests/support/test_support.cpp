#include "test_support.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace fs = std::filesystem;

namespace pray::test {
namespace {
struct Cleanup {
  std::vector<std::string> dirs;
  ~Cleanup() {
    for (const auto& d : dirs) {
      std::error_code ec;
      fs::remove_all(d, ec);
    }
  }
};
Cleanup& cleanup() {
  static Cleanup c;
  return c;
}
// Environment defaults of every test binary (see tests/CMakeLists.txt):
// set before main() so that library code and child processes see them.
struct Defaults {
  Defaults() {
#ifdef PRAY_TEST_BINARY
    setenv("PRAY_BINARY", PRAY_TEST_BINARY, 0);
    setenv("PRAY_SOURCE_DIR", PRAY_TEST_SOURCE_DIR, 0);
    setenv("POCL_CACHE_DIR", PRAY_TEST_POCL_CACHE, 0);
    if (*PRAY_TEST_MPIEXEC) setenv("PRAY_MPIEXEC", PRAY_TEST_MPIEXEC, 0);
#endif
    // Open MPI refuses root without these (CI runs as root).
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 0);
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 0);
    setenv("OMPI_MCA_rmaps_base_oversubscribe", "1", 0);
  }
};
const Defaults defaults;

}  // namespace

std::string temp_dir(const std::string& tag) {
  std::string base = fs::temp_directory_path().string() + "/pray-test-" + tag + "-XXXXXX";
  std::vector<char> buf(base.begin(), base.end());
  buf.push_back('\0');
  if (!mkdtemp(buf.data())) throw std::runtime_error("mkdtemp failed");
  cleanup().dirs.emplace_back(buf.data());
  return buf.data();
}

std::string write_file(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream f(path, std::ios::binary);
  f << text;
  return path;
}

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

RunResult run_pray(const std::string& args, const std::string& env) {
  // CTest sets PRAY_BINARY; run by hand, the binary sits one level above
  // the test executables (build/tests/x -> build/pray).
  const char* bin = std::getenv("PRAY_BINARY");
  std::string exe =
      bin ? bin
          : (fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "pray").string();
  std::string dir = temp_dir("run");
  std::string cmd =
      (env.empty() ? "" : env + " ") + exe + " " + args + " >" + dir + "/out 2>" + dir + "/err";
  RunResult r;
  int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_file(dir + "/out");
  r.err = read_file(dir + "/err");
  return r;
}

std::string slabs_off(int n) {
  std::ostringstream out;
  out << 8 * n << " " << 6 * n << "\n";
  for (int k = 0; k < n; ++k)
    for (int c = 0; c < 8; ++c) {  // corner c: x = bit 0, y = bit 1, z = bit 2
      const double z = (k + ((c & 4) ? 0.5 : 0.0)) / n;
      out << (c & 1) << " " << ((c >> 1) & 1) << " " << z << " " << double(k) / n << "\n";
    }
  // The 6 tetrahedra around the diagonal 0-7 (Kuhn's split).
  const int kTets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7},
                           {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
  for (int k = 0; k < n; ++k)
    for (const auto& t : kTets)
      out << 8 * k + t[0] << " " << 8 * k + t[1] << " " << 8 * k + t[2] << " " << 8 * k + t[3]
          << "\n";
  return out.str();
}

RawMesh cracked_cubes(bool crack) {
  RawMesh r;
  r.source = crack ? "crack" : "joined";
  for (int layer = 0; layer < (crack ? 4 : 3); ++layer) {
    const float z = float(crack ? (layer + 1) / 2 : layer);
    for (int i = 0; i < 4; ++i)
      r.add_vertex(float(i == 1 || i == 2), float(i >= 2), z, z + float(i) / 8);
  }
  for (int cube = 0; cube < 2; ++cube) {
    const int b = crack ? 8 * cube : 4 * cube;
    r.add_hexahedron({b, b + 1, b + 2, b + 3, b + 4, b + 5, b + 6, b + 7});
  }
  return r;
}

}  // namespace pray::test
