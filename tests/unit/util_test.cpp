// The util layer's promises: threads that cannot start, private
// folders for code pray loads, output files that appear whole, printable
// and UTF-8 text.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "test_support.h"
#include "util/atomic_file.h"
#include "util/parallel.h"
#include "util/private_dir.h"
#include "util/text_reader.h"

namespace pray {
namespace {

namespace fs = std::filesystem;

#ifndef PRAY_TEST_SANITIZED
// Bytes of address space this process has mapped (VmSize).
uint64_t mapped_bytes() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmSize:", 0) == 0) return std::stoull(line.substr(7)) * 1024;
  return 0;
}
#endif

// Under an address-space limit a thread's stack (8 MiB) cannot be mapped:
// std::thread throws.  run_on_threads then runs the work of a thread that
// cannot start on the calling thread, and never destroys the started
// threads while they run (std::terminate, signal 6, no message).
TEST(RunOnThreads, AThreadThatCannotStartRunsItsWorkOnTheCaller) {
#ifdef PRAY_TEST_SANITIZED
  GTEST_SKIP() << "sanitizers need far more address space than any limit this test sets";
#else
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::vector<std::atomic<int> > done(16);
    const rlimit limit{mapped_bytes() + (4 << 20), RLIM_INFINITY};
    if (setrlimit(RLIMIT_AS, &limit) != 0) _exit(10);
    int errors = 0;
    try {
      run_on_threads(done.size(), [&](size_t i) { done[i] += 1; });
    } catch (...) {
      errors = 1;
    }
    for (const auto& d : done)
      if (d != 1) _exit(11);
    _exit(errors ? 12 : 0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0);
#endif
}

TEST(RunOnThreads, AWorkersExceptionIsRethrownOnTheCaller) {
  EXPECT_THROW(run_on_threads(4,
                              [](size_t i) {
                                if (i == 2) throw std::runtime_error("worker 2");
                              }),
               std::runtime_error);
}

// PoCL loads the kernel binaries it finds in its cache folder: a folder
// another user made first, or a symlink planted in /tmp, must not be used.
TEST(PrivateDir, CreatesItPrivateOrRefusesOneThatIsNot) {
  const std::string dir = test::temp_dir("private");
  const std::string made = dir + "/a/b/cache";
  EXPECT_EQ(make_private_dir(made), "");
  struct stat st {};
  ASSERT_EQ(::lstat(made.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  EXPECT_EQ(make_private_dir(made), "");  // again: it is ours

  const std::string elsewhere = dir + "/attacker";
  fs::create_directories(elsewhere);
  const std::string link = dir + "/link";
  fs::create_directory_symlink(elsewhere, link);
  EXPECT_EQ(make_private_dir(link), "a symbolic link");

  const std::string open = dir + "/open";
  fs::create_directories(open);
  ::chmod(open.c_str(), 0777);
  EXPECT_EQ(make_private_dir(open), "writable by others");

  if (::getuid() == 0) {  // as root, a folder of another user can be made
    const std::string theirs = dir + "/theirs";
    fs::create_directories(theirs);
    ::chmod(theirs.c_str(), 0700);
    ASSERT_EQ(::chown(theirs.c_str(), 65534, 65534), 0);
    EXPECT_EQ(make_private_dir(theirs), "owned by uid 65534");
  }

  std::vector<std::string> refused;
  EXPECT_EQ(choose_private_dir({link, open, made}, dir, &refused), made);
  EXPECT_EQ(refused.size(), 2u);
  const std::string fresh = choose_private_dir({link, open}, dir);
  ASSERT_FALSE(fresh.empty());
  EXPECT_EQ(fresh.rfind(dir + "/pray-", 0), 0u) << fresh;
  ASSERT_EQ(::lstat(fresh.c_str(), &st), 0);
  EXPECT_TRUE(S_ISDIR(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  EXPECT_TRUE(fs::is_empty(elsewhere));
}

// The temporary name of an output is predictable (<name>.tmp-<pid>-<n>): one
// planted as a symlink to another file must not be written through.
TEST(AtomicFile, APlantedSymlinkIsNeverWrittenThrough) {
  const std::string dir = test::temp_dir("atomic");
  const std::string victim = test::write_file(dir + "/victim", "keep me");
  for (int n = 1; n <= 8; ++n)  // the next names this process would use
    fs::create_symlink(
        victim, dir + "/out.json.tmp-" + std::to_string(::getpid()) + "-" + std::to_string(n));
  AtomicFile file(dir + "/out.json");
  file.write("{}", 2);
  file.commit();
  EXPECT_EQ(test::read_file(victim), "keep me");
  EXPECT_EQ(test::read_file(dir + "/out.json"), "{}");
}

// C1 controls (U+0080..U+009F) drive terminals as C0 ones do: CSI is C2 9B
// in UTF-8 and 9B to an 8-bit terminal.  Other UTF-8 passes unchanged.
TEST(Text, PrintableEscapesC1ControlsAndBytesThatAreNotUtf8) {
  EXPECT_EQ(text::printable("a\x1b[2Jb"), "a\\x1b[2Jb");
  EXPECT_EQ(text::printable("csi \xc2\x9b"
                            "2J"),
            "csi \\xc2\\x9b2J");
  EXPECT_EQ(text::printable("osc \xc2\x9d"), "osc \\xc2\\x9d");
  EXPECT_EQ(text::printable("lone \x9b"), "lone \\x9b");
  EXPECT_EQ(text::printable("bad \xff\xfe"), "bad \\xff\\xfe");
  EXPECT_EQ(text::printable("cut \xe2\x82"), "cut \\xe2\\x82");
  EXPECT_EQ(text::printable("overlong \xc0\xaf"), "overlong \\xc0\\xaf");
  EXPECT_EQ(text::printable("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x99\x82"),
            "caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x99\x82");
  EXPECT_EQ(text::printable("nbsp \xc2\xa0"), "nbsp \xc2\xa0");
}

TEST(Text, ValidUtf8KeepsUtf8AndEscapesTheRest) {
  EXPECT_EQ(text::valid_utf8("s\xff"
                             "x"),
            "s\\xffx");
  EXPECT_EQ(text::valid_utf8("\xc3\xa9\xed\xa0\x80"), "\xc3\xa9\\xed\\xa0\\x80");  // a surrogate
  EXPECT_EQ(text::valid_utf8("tab\there"), "tab\there");
}

}  // namespace
}  // namespace pray
