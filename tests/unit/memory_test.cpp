// tests/unit/memory_test.cpp — host/util/memory: available memory from fake
// /proc and /sys trees (cgroup v1 and v2), byte counts, the render estimate
// and the refusal message.
#include "util/memory.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "mesh/loaders.h"
#include "mesh/mesh.h"
#include "render/render_memory.h"
#include "test_support.h"

namespace pray {
namespace {

constexpr uint64_t kMiB = uint64_t(1) << 20, kGiB = uint64_t(1) << 30;

// A fake root with /proc/meminfo (MemAvailable in kB) and /proc/self/cgroup.
std::string fake_root(const std::string& tag, uint64_t mem_available, const std::string& cgroup) {
  const std::string root = test::temp_dir("memory-" + tag);
  test::write_file(root + "/proc/meminfo", "MemTotal:       99999999 kB\nMemAvailable:   " +
                                               std::to_string(mem_available / 1024) +
                                               " kB\nMemAvailableX: 1 kB\n");
  test::write_file(root + "/proc/self/cgroup", cgroup);
  return root;
}

// One cgroup directory: its limit, usage and inactive page cache.
void cgroup_dir(const std::string& dir, const std::string& limit_file, const std::string& limit,
                const std::string& usage_file, uint64_t usage, const std::string& inactive_key,
                uint64_t inactive) {
  test::write_file(dir + "/cgroup.procs", "1\n");
  test::write_file(dir + "/" + limit_file, limit + "\n");
  test::write_file(dir + "/" + usage_file, std::to_string(usage) + "\n");
  test::write_file(dir + "/memory.stat", "anon 5\n" + inactive_key + " " +
                                             std::to_string(inactive) + "\nactive_file 7\n");
}

TEST(Memory, ParsesAndFormatsByteCounts) {
  EXPECT_EQ(parse_byte_count("123"), 123u);
  EXPECT_EQ(parse_byte_count(" 64K\n"), 64u * 1024);
  EXPECT_EQ(parse_byte_count("1.5G"), 3 * kGiB / 2);
  EXPECT_EQ(parse_byte_count("2 GiB"), 2 * kGiB);
  EXPECT_EQ(parse_byte_count("12345 kB"), 12345u * 1024);
  EXPECT_EQ(parse_byte_count("1t"), kGiB * 1024);
  for (const char* bad : {"", "max", "-1", "12 apples", "1.2.3", "G"})
    EXPECT_FALSE(parse_byte_count(bad).has_value()) << bad;
  EXPECT_EQ(format_bytes(512), "512 B");
  EXPECT_EQ(format_bytes(1536), "1.5 KiB");
  EXPECT_EQ(format_bytes(96 * kGiB + kGiB / 10), "96.1 GiB");
  EXPECT_EQ(format_bytes(UINT64_MAX), "unlimited");
}

TEST(Memory, MemAvailableWithoutCgroupLimits) {
  const std::string root = fake_root("plain", 8 * kGiB, "0::/\n");
  test::write_file(root + "/sys/fs/cgroup/memory.max", "max\n");  // the root: no limit
  const AvailableMemory m = available_memory(root);
  EXPECT_EQ(m.bytes, 8 * kGiB);
  EXPECT_EQ(m.source, "MemAvailable");
}

TEST(Memory, CgroupV2LimitMinusUsageNotCountingInactiveFiles) {
  const std::string root = fake_root("v2", 8 * kGiB, "0::/slurm/job7\n");
  cgroup_dir(root + "/sys/fs/cgroup/slurm/job7", "memory.max", std::to_string(2 * kGiB),
             "memory.current", kGiB, "inactive_file", 512 * kMiB);
  cgroup_dir(root + "/sys/fs/cgroup/slurm", "memory.max", "max", "memory.current", 5 * kGiB,
             "inactive_file", 0);
  const AvailableMemory m = available_memory(root);
  EXPECT_EQ(m.bytes, 2 * kGiB - (kGiB - 512 * kMiB));
  EXPECT_NE(m.source.find("slurm/job7/memory.max"), std::string::npos) << m.source;
}

TEST(Memory, CgroupV1TakesTheTightestAncestorAndIgnoresNoLimit) {
  const std::string root =
      fake_root("v1", 64 * kGiB, "12:cpu,cpuacct:/a/b\n4:memory:/a/b\n1:name=systemd:/x\n");
  const std::string mount = root + "/sys/fs/cgroup/memory";
  cgroup_dir(mount + "/a/b", "memory.limit_in_bytes", "9223372036854771712",
             "memory.usage_in_bytes", kGiB, "total_inactive_file", 0);  // "no limit"
  cgroup_dir(mount + "/a", "memory.limit_in_bytes", std::to_string(4 * kGiB),
             "memory.usage_in_bytes", 3 * kGiB, "total_inactive_file", kGiB);
  const AvailableMemory m = available_memory(root);
  EXPECT_EQ(m.bytes, 2 * kGiB);
  EXPECT_NE(m.source.find("/a/memory.limit_in_bytes"), std::string::npos) << m.source;
}

// Usage over the limit (a cgroup over its memory.max, being reclaimed)
// leaves nothing: limit - usage in unsigned arithmetic would wrap to
// nearly 2^64 and the budget fall back to MemAvailable.
TEST(Memory, CgroupUsageOverItsLimitLeavesNothing) {
  const std::string root = fake_root("over", 8 * kGiB, "0::/job\n");
  cgroup_dir(root + "/sys/fs/cgroup/job", "memory.max", std::to_string(kGiB), "memory.current",
             kGiB + 4096, "inactive_file", 0);
  const AvailableMemory m = available_memory(root);
  EXPECT_EQ(m.bytes, 0u);
  EXPECT_NE(m.source.find("job/memory.max"), std::string::npos) << m.source;
  const std::string v1 = fake_root("over-v1", 8 * kGiB, "4:memory:/job\n");
  cgroup_dir(v1 + "/sys/fs/cgroup/memory/job", "memory.limit_in_bytes", std::to_string(kGiB),
             "memory.usage_in_bytes", 3 * kGiB, "total_inactive_file", kGiB);
  EXPECT_EQ(available_memory(v1).bytes, 0u);
}

// ulimit -v: the limit minus the address space mapped now (statm), in a
// child that sets RLIMIT_AS (the test's own process keeps its limits).
TEST(Memory, TheAddressSpaceLimitCounts) {
#ifdef PRAY_TEST_SANITIZED
  GTEST_SKIP() << "a sanitizer's shadow memory does not run under an address-space limit";
#endif
  const std::string root = fake_root("as", 64 * kGiB, "0::/\n");
  test::write_file(root + "/proc/self/statm", "25600 100 10 1 0 50 0\n");  // 100 MiB at 4 KiB pages
  const uint64_t mapped = 25600 * uint64_t(::sysconf(_SC_PAGESIZE));
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const rlimit limit{rlim_t(2 * kGiB), RLIM_INFINITY};
    if (::setrlimit(RLIMIT_AS, &limit) != 0) _exit(10);
    const AvailableMemory m = available_memory(root);
    if (m.source != "RLIMIT_AS, ulimit -v") _exit(11);
    if (m.bytes != 2 * kGiB - mapped) _exit(12);
    // mapped past the limit: nothing, not a wrap
    test::write_file(root + "/proc/self/statm", std::to_string(3 * kGiB / 4096) + " 1 1 1 0 1 0\n");
    if (::sysconf(_SC_PAGESIZE) == 4096 && available_memory(root).bytes != 0) _exit(13);
    // the real process: its own statm
    const AvailableMemory here = available_memory();
    _exit(here.source == "RLIMIT_AS, ulimit -v" && here.bytes < 2 * kGiB ? 0 : 14);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

// One allocation sized by input: refused before it is made, naming what
// and how much; small ones read the limits once they add up to 1 MiB.
TEST(Memory, AllocationsAndGrowingStructuresAreChecked) {
  setenv("PRAY_MEMORY_LIMIT", "3M", 1);
  try {
    check_allocation("x.vtu", "decoding DataArray 'Points'", 4 * kMiB);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "x.vtu: decoding DataArray 'Points' needs 4.0 MiB, 3.0 MiB available "
                 "(PRAY_MEMORY_LIMIT)");
  }
  EXPECT_NO_THROW(check_allocation("x.vtu", "a little", 2 * kMiB));
  EXPECT_NO_THROW(for (int i = 0; i < 100; ++i) check_allocation("x.vtu", "small", 64 * 1024));
  MemoryMeter tree("x.vtu", "its XML element tree");
  tree.add(2 * kMiB);
  tree.remove(kMiB);
  EXPECT_EQ(tree.held(), kMiB);
  EXPECT_TRUE(tree.try_add(kMiB));
  EXPECT_FALSE(tree.try_add(2 * kMiB));
  EXPECT_EQ(tree.held(), 2 * kMiB);
  try {
    tree.add(2 * kMiB);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(
        e.what(),
        "x.vtu: its XML element tree needs 4.0 MiB, 3.0 MiB available (PRAY_MEMORY_LIMIT)");
  }
  unsetenv("PRAY_MEMORY_LIMIT");
}

TEST(Memory, CgroupNamespaceUsesTheMountItself) {
  // Inside a container the path in /proc/self/cgroup is the host's.
  const std::string root = fake_root("ns", 8 * kGiB, "0::/kubepods/pod1/ctr\n");
  cgroup_dir(root + "/sys/fs/cgroup", "memory.max", std::to_string(kGiB), "memory.current",
             256 * kMiB, "inactive_file", 0);
  EXPECT_EQ(available_memory(root).bytes, kGiB - 256 * kMiB);
}

TEST(Memory, ExplicitLimitAndTheRealMachine) {
  const std::string root = fake_root("env", 8 * kGiB, "");
  setenv("PRAY_MEMORY_LIMIT", "1G", 1);
  const AvailableMemory limited = available_memory(root);
  unsetenv("PRAY_MEMORY_LIMIT");
  EXPECT_EQ(limited.bytes, kGiB);
  EXPECT_EQ(limited.source, "PRAY_MEMORY_LIMIT");
  EXPECT_EQ(available_memory(test::temp_dir("memory-none")).bytes, UINT64_MAX);
  const AvailableMemory here = available_memory();
  EXPECT_GT(here.bytes, 16 * kMiB);
  EXPECT_LT(here.bytes, UINT64_MAX);
}

TEST(Memory, RenderEstimateFollowsWhatTheRendererAllocates) {
  RenderShape s;
  s.width = s.height = 1024;
  s.devices = 1;
  s.vertices = 100000;
  s.tets = 500000;
  const MemoryEstimate one = estimate_render_memory(s);
  // 37 bytes of frame buffers, 32 of cost maps and 8 for encoding per pixel.
  EXPECT_EQ(one.frame, uint64_t(1024 * 1024) * 77);
  // Mesh: 16 per vertex + 32 per tet + boundary faces, screen vertices.
  EXPECT_GT(one.mesh, uint64_t(100000 * 16 + 500000 * 32 + 100000 * 16));
  EXPECT_LT(one.mesh, one.frame);
  s.devices = 8;
  const MemoryEstimate eight = estimate_render_memory(s);
  EXPECT_EQ(eight.frame, one.frame);  // one frame per rank, not per thread
  EXPECT_GT(eight.devices, 7 * one.devices);
  s.double_precision = true;
  EXPECT_GT(estimate_render_memory(s).total(), eight.total());
  s.opencl = true;
  EXPECT_GT(estimate_render_memory(s).mesh, estimate_render_memory(RenderShape(s)).mesh - 1);
  // 8192^2 on 64 threads: the frame is once per rank, a few GiB, not 12 GB per thread set.
  RenderShape big;
  big.width = big.height = 8192;
  big.devices = 64;
  big.tets = 1000000;
  big.vertices = 200000;
  const MemoryEstimate e = estimate_render_memory(big);
  EXPECT_GT(e.frame, 4 * kGiB);
  EXPECT_LT(e.total(), 8 * kGiB);
  // Absurd shapes saturate instead of wrapping around.
  RenderShape absurd;
  absurd.width = absurd.height = int64_t(1) << 40;
  EXPECT_EQ(estimate_render_memory(absurd).frame, UINT64_MAX);
}

TEST(Memory, LoadAndBuildEstimates) {
  EXPECT_EQ(estimate_load_memory(1000), 1500u);
  EXPECT_EQ(estimate_load_memory(UINT64_MAX), UINT64_MAX);
  EXPECT_EQ(estimate_build_memory(10, 100), 10u * 48 + 100u * 112);
}

TEST(Memory, RefusalNamesTheSizeOrTheMeshAndBothFigures) {
  const AvailableMemory small{11 * kGiB + kGiB / 5, "MemAvailable"};
  RenderShape s;
  s.width = s.height = 65536;
  try {
    check_render_memory(s, "big.vtk", small);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("--size 65536: the frame (frame buffers ", 0), 0u) << m;
    EXPECT_NE(m.find(" needs 309"), std::string::npos) << m;  // 308 GiB + device sets
    EXPECT_NE(m.find(", 11.2 GiB available (MemAvailable)"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
  RenderShape mesh_heavy;
  mesh_heavy.width = 64;
  mesh_heavy.height = 32;
  mesh_heavy.tets = int64_t(1) << 32;
  mesh_heavy.vertices = int64_t(1) << 30;
  try {
    check_render_memory(mesh_heavy, "big.vtk", small);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("big.vtk: the mesh (", 0), 0u) << e.what();
  }
  s.width = s.height = 256;
  EXPECT_NO_THROW(check_render_memory(s, "big.vtk", small));
  EXPECT_NO_THROW(check_memory("x", "it", 10, AvailableMemory{10, "t"}));
  EXPECT_THROW(check_memory("x", "it", 11, AvailableMemory{10, "t"}), InputError);
}

}  // namespace
}  // namespace pray
