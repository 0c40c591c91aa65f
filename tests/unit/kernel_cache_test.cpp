// tests/unit/kernel_cache_test.cpp — util/kernel_cache: PoCL's cache
// entries checked before PoCL loads them.  A truncated program.bc or kernel
// .so aborted every later run (SIGABRT in PoCL) until the folder was
// deleted; a damaged entry is found and removed (PoCL builds it again,
// tests/kernel/opencl_faults_test.cpp), a whole one is kept.
#include "util/kernel_cache.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "test_support.h"

namespace pray {
namespace {

namespace fs = std::filesystem;

// LLVM's bitstream writer, enough for top-level blocks.
struct BitWriter {
  std::string bytes;
  size_t bits = 0;
  void put(uint64_t v, unsigned width) {
    for (unsigned i = 0; i < width; ++i, ++bits) {
      if (bits % 8 == 0) bytes.push_back('\0');
      if ((v >> i) & 1) bytes.back() = char(bytes.back() | (1 << (bits % 8)));
    }
  }
  void vbr(uint64_t v, unsigned width) {
    const uint64_t low = (uint64_t(1) << (width - 1)) - 1;
    while (v > low) {
      put((v & low) | (low + 1), width);
      v >>= width - 1;
    }
    put(v, width);
  }
  void align32() {
    while (bits % 32) put(0, 1);
  }
};

// 'BC' 0xC0DE, then a block per (id, size in 32-bit words): ENTER_SUBBLOCK,
// the block id, the abbreviation width, the length, a body that long.
std::string bitcode(const std::vector<std::pair<unsigned, uint32_t>>& blocks) {
  BitWriter w;
  w.bytes = std::string("BC\xC0\xDE", 4);
  w.bits = 32;
  for (const auto& [id, n] : blocks) {
    w.put(1, 2);
    w.vbr(id, 8);
    w.vbr(3, 4);
    w.align32();
    w.put(n, 32);
    for (uint32_t k = 0; k < n; ++k) w.put(0x5a5a5a5a + k, 32);
  }
  return w.bytes;
}

// What LLVM writes: IDENTIFICATION (13), MODULE (8), SYMTAB (25), STRTAB (23).
std::string module_bitcode() {
  return bitcode({{13, 3}, {8, 40}, {25, 2}, {23, 5}});
}

// A minimal 64-bit little-endian ELF: the header, one program header and
// one section header, the segment and the section covering the file.
std::string elf64(size_t payload) {
  std::string f(64 + 56 + 64 + payload, '\0');
  const auto put = [&](size_t at, uint64_t v, size_t n) {
    for (size_t i = 0; i < n; ++i) f[at + i] = char((v >> (8 * i)) & 0xff);
  };
  f[0] = 0x7f, f[1] = 'E', f[2] = 'L', f[3] = 'F', f[4] = 2, f[5] = 1, f[6] = 1;
  put(0x10, 3, 2);            // ET_DYN
  put(0x20, 64, 8);           // e_phoff
  put(0x28, 120, 8);          // e_shoff
  put(0x36, 56, 2);           // e_phentsize
  put(0x38, 1, 2);            // e_phnum
  put(0x3A, 64, 2);           // e_shentsize
  put(0x3C, 1, 2);            // e_shnum
  put(64 + 8, 0, 8);          // p_offset
  put(64 + 32, f.size(), 8);  // p_filesz
  put(120 + 4, 1, 4);         // SHT_PROGBITS
  put(120 + 24, 184, 8);      // sh_offset
  put(120 + 32, payload, 8);  // sh_size
  return f;
}

TEST(KernelCache, BitcodeMustEndWhereItsBlocksDo) {
  const std::string whole = module_bitcode();
  EXPECT_EQ(bitcode_problem(whole), "");
  EXPECT_EQ(bitcode_problem(whole + std::string(8, '\0')), "");  // padding after the last block
  for (size_t cut = 0; cut < whole.size(); ++cut)
    EXPECT_NE(bitcode_problem(whole.substr(0, cut)), "") << "cut at " << cut;
  // In the module (the truncation the issue found: 100 bytes of 234452).
  EXPECT_EQ(bitcode_problem(whole.substr(0, 100)),
            "truncated: a block of 160 bytes at byte 32 ends past the file's 100");
  // On a block's edge: the string table is missing.
  const size_t module_end = 4 + 8 + 12 + 8 + 160;
  EXPECT_EQ(bitcode_problem(whole.substr(0, module_end)),
            "truncated: no string table after the module");
  EXPECT_EQ(bitcode_problem(bitcode({{13, 3}})), "no module block");
  EXPECT_NE(bitcode_problem("\x7f"
                            "ELF...."),
            "");
  EXPECT_NE(bitcode_problem(whole + "junk"), "");
  // The wrapper: magic, version, offset, size, CPU type, then the bitcode.
  std::string wrapped(20, '\0');
  const auto put = [&](size_t at, uint32_t v) {
    for (size_t i = 0; i < 4; ++i) wrapped[at + i] = char((v >> (8 * i)) & 0xff);
  };
  put(0, 0x0B17C0DE), put(8, 20), put(12, uint32_t(whole.size()));
  EXPECT_EQ(bitcode_problem(wrapped + whole), "");
  EXPECT_NE(bitcode_problem(wrapped + whole.substr(0, whole.size() / 2)), "");
}

TEST(KernelCache, ElfHeadersSegmentsAndSectionsMustLieInTheFile) {
  const std::string whole = elf64(100);
  EXPECT_EQ(elf_problem(whole), "");
  EXPECT_NE(elf_problem(whole.substr(0, 100)).find("truncated: its program headers"),
            std::string::npos)
      << elf_problem(whole.substr(0, 100));
  EXPECT_NE(elf_problem(whole.substr(0, 150)).find("truncated: its section headers"),
            std::string::npos);
  EXPECT_NE(elf_problem(whole.substr(0, whole.size() - 1)).find("truncated: segment 0"),
            std::string::npos);
  EXPECT_NE(elf_problem(""), "");
  EXPECT_NE(elf_problem(std::string(80, 'x')), "");
  // A real shared object: the pray binary (a position-independent executable).
  const char* bin = std::getenv("PRAY_BINARY");
  ASSERT_NE(bin, nullptr);
  const std::string pray = test::read_file(bin);
  EXPECT_EQ(elf_problem(pray), "");
  EXPECT_NE(elf_problem(pray.substr(0, pray.size() / 2)), "");
  EXPECT_NE(elf_problem(pray.substr(0, 100)), "");
}

TEST(KernelCache, DamagedEntriesAreRemovedWholeOnesKept) {
  const std::string cache = test::temp_dir("pocl-cache");
  const std::string good = cache + "/AB/GOODHASH", bad_bc = cache + "/CD/BADBC",
                    bad_so = cache + "/CD/BADSO";
  test::write_file(good + "/program.bc", module_bitcode());
  test::write_file(good + "/k/8-1-1-goffs0-smallgrid/k.so", elf64(64));
  test::write_file(good + "/last_accessed", "");
  test::write_file(bad_bc + "/program.bc", module_bitcode().substr(0, 100));
  test::write_file(bad_bc + "/k/8-1-1-goffs0-smallgrid/k.so", elf64(64));
  test::write_file(bad_so + "/program.bc", module_bitcode());
  test::write_file(bad_so + "/k/64-1-1-goffs0-smallgrid/k.so", elf64(64).substr(0, 100));
  test::write_file(cache + "/tempfile_x", "being written");
  fs::create_directory_symlink(bad_bc, cache + "/CD/LINK");  // not an entry of its own
  const std::vector<std::string> removed = remove_damaged_kernel_cache_entries(cache);
  ASSERT_EQ(removed.size(), 2u);
  std::vector<std::string> sorted = removed;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted[0].rfind(bad_bc + ": program.bc: truncated", 0), 0u) << sorted[0];
  EXPECT_EQ(sorted[1].rfind(bad_so + ": k/64-1-1-goffs0-smallgrid/k.so: truncated", 0), 0u)
      << sorted[1];
  EXPECT_FALSE(fs::exists(bad_bc));
  EXPECT_FALSE(fs::exists(bad_so));
  EXPECT_TRUE(fs::exists(good + "/program.bc"));
  EXPECT_TRUE(fs::exists(good + "/k/8-1-1-goffs0-smallgrid/k.so"));
  EXPECT_TRUE(fs::exists(cache + "/tempfile_x"));
  EXPECT_TRUE(remove_damaged_kernel_cache_entries(cache).empty());
  EXPECT_TRUE(remove_damaged_kernel_cache_entries(cache + "/missing").empty());
}

}  // namespace
}  // namespace pray
