// fuzz/smoke_test.cpp — the fuzz targets without libFuzzer: every seed of
// fuzz/corpus/<target>/ and 20000 deterministic mutations of them
// through the same entries (entries.h), so that a normal (g++) build and
// the sanitizer builds exercise them on every test run.
#include <gtest/gtest.h>
#include <malloc.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz/entries.h"

// The heap watch of entries.h: every C++ allocation of this test binary
// counted (glibc's malloc_usable_size), for the vtu entry's budgeted pass.
namespace {

std::atomic<uint64_t> g_in_use{0}, g_peak{0};

void* counted(size_t n) {
  void* p = std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  const uint64_t now = g_in_use.fetch_add(malloc_usable_size(p)) + malloc_usable_size(p);
  uint64_t peak = g_peak.load();
  while (now > peak && !g_peak.compare_exchange_weak(peak, now)) {
  }
  return p;
}

void uncounted(void* p) noexcept {
  if (!p) return;
  g_in_use.fetch_sub(malloc_usable_size(p));
  std::free(p);
}

}  // namespace

void* operator new(size_t n) {
  return counted(n);
}
void* operator new[](size_t n) {
  return counted(n);
}
void operator delete(void* p) noexcept {
  uncounted(p);
}
void operator delete[](void* p) noexcept {
  uncounted(p);
}
void operator delete(void* p, size_t) noexcept {
  uncounted(p);
}
void operator delete[](void* p, size_t) noexcept {
  uncounted(p);
}

namespace pray::fuzz {
namespace {

const bool kWatching = [] {
  HeapWatch& w = heap_watch();
  w.in_use = [] { return g_in_use.load(); };
  w.peak = [] { return g_peak.load(); };
  w.reset = [] { g_peak.store(g_in_use.load()); };
  return true;
}();

namespace fs = std::filesystem;

constexpr int kMutationsPerTarget = 20000;

fs::path corpus_dir(const std::string& target) {
  const char* root = std::getenv("PRAY_SOURCE_DIR");
  const fs::path base = root ? fs::path(root) : fs::path(__FILE__).parent_path().parent_path();
  return base / "fuzz" / "corpus" / target;
}

std::vector<std::string> seeds(const std::string& target) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(corpus_dir(target)))
    if (entry.is_regular_file()) files.push_back(entry.path());
  std::sort(files.begin(), files.end());  // a fixed order: the mutations are reproducible
  std::vector<std::string> out;
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    out.push_back(bytes.str());
  }
  return out;
}

// Numbers a hostile header would use in place of a count, an index or a value.
const char* const kInteresting[] = {"0",
                                    "-1",
                                    "1",
                                    "2147483647",
                                    "2147483648",
                                    "4294967295",
                                    "4294967296",
                                    "1e12",
                                    "1000000000000",
                                    "9223372036854775807",
                                    "-9223372036854775808",
                                    "nan",
                                    "inf",
                                    "-inf",
                                    "1e39",
                                    "1e-46",
                                    "0x10"};

// One of libFuzzer's simpler mutations, chosen by `rng`.
std::string mutate(std::string s, std::mt19937& rng) {
  const auto pick = [&](size_t n) { return n == 0 ? size_t(0) : size_t(rng() % n); };
  switch (rng() % 7) {
    case 0:  // flip a bit
      if (!s.empty()) s[pick(s.size())] ^= char(1u << (rng() % 8));
      break;
    case 1:  // random byte
      if (!s.empty()) s[pick(s.size())] = char(rng());
      break;
    case 2:  // truncate
      s.resize(pick(s.size() + 1));
      break;
    case 3: {  // delete a range
      const size_t at = pick(s.size() + 1), n = std::min(s.size() - at, pick(16) + 1);
      s.erase(at, n);
      break;
    }
    case 4: {  // duplicate a range
      const size_t at = pick(s.size() + 1), n = std::min(s.size() - at, pick(64) + 1);
      s.insert(at, s.substr(at, n));
      break;
    }
    case 5:  // insert a byte
      s.insert(pick(s.size() + 1), 1, char(rng()));
      break;
    default: {  // replace a decimal number with an interesting one
      std::vector<size_t> starts;
      for (size_t i = 0; i < s.size(); ++i)
        if (s[i] >= '0' && s[i] <= '9' && (i == 0 || s[i - 1] == ' ' || s[i - 1] == '\n'))
          starts.push_back(i);
      if (starts.empty()) break;
      const size_t at = starts[pick(starts.size())];
      size_t end = at;
      while (end < s.size() && s[end] != ' ' && s[end] != '\n') ++end;
      s.replace(at, end - at, kInteresting[pick(std::size(kInteresting))]);
    }
  }
  return s;
}

}  // namespace

// Test names and failure messages show the target's name.
void PrintTo(const Target& target, std::ostream* os) {
  *os << target.name;
}

namespace {

void save(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

class FuzzSmoke : public testing::TestWithParam<Target> {};

// Stderr is captured (loader warnings would flood the log), so a crash's
// report is lost with it: each input is saved first to
// /dev/shm/fuzz_smoke_<target>-<pid>.last, and PRAY_FUZZ_REPLAY=<that file> runs
// only it, uncaptured.
TEST_P(FuzzSmoke, SeedsAndMutationsKeepThePromises) {
  const Target& target = GetParam();
  const auto run = [&](const std::string& input) {
    target.entry(reinterpret_cast<const uint8_t*>(input.data()), input.size());
  };
  if (const char* replay = std::getenv("PRAY_FUZZ_REPLAY")) {
    std::ifstream in(replay, std::ios::binary);
    ASSERT_TRUE(in) << replay;
    std::ostringstream bytes;
    bytes << in.rdbuf();
    return run(bytes.str());
  }
  const std::vector<std::string> corpus = seeds(target.name);
  ASSERT_FALSE(corpus.empty()) << "no seeds in " << corpus_dir(target.name);
  // In memory when /dev/shm exists: thousands of writes to a disk take seconds.
  const fs::path scratch = fs::is_directory("/dev/shm") ? "/dev/shm" : fs::temp_directory_path();
  const fs::path last = scratch / ("fuzz_smoke_" + std::string(target.name) + "-" +
                                   std::to_string(getpid()) + ".last");
  std::printf("a crash's input: %s (replay: PRAY_FUZZ_REPLAY=that file)\n", last.c_str());
  std::fflush(stdout);
  const auto run_saved = [&](const std::string& input) {
    save(last, input);
    run(input);
  };
  testing::internal::CaptureStderr();
  for (const auto& seed : corpus) run_saved(seed);
  std::mt19937 rng(20240901);
  for (int i = 0; i < kMutationsPerTarget; ++i) {
    std::string input = corpus[size_t(i) % corpus.size()];
    for (int k = 0, n = 1 + int(rng() % 4); k < n; ++k) input = mutate(std::move(input), rng);
    run_saved(input);
  }
  testing::internal::GetCapturedStderr();
  fs::remove(last);
}

// What the mutations of small seeds cannot reach: inputs a thousand times
// the seeds' size through the vtu entry, whose budgeted pass must refuse
// them without holding more than heap_bound (entries.h) — a compressed
// block inflating to 64 MiB from 64 KiB, and 1 MiB of <a/> elements (an
// element tree of ~40 MiB unchecked).  Each is refused by the budget.
TEST(FuzzSmokeBudget, InflationAndElementTreesStayWithinTheBudget) {
  ASSERT_TRUE(kWatching);
  std::string zeros(size_t(64) << 20, '\0');
  std::vector<unsigned char> packed(compressBound(uLong(zeros.size())));
  uLongf packed_size = uLongf(packed.size());
  ASSERT_EQ(compress2(packed.data(), &packed_size, reinterpret_cast<const Bytef*>(zeros.data()),
                      uLong(zeros.size()), 9),
            Z_OK);
  zeros = std::string();
  std::string header;
  const auto u64 = [&](uint64_t v) {
    for (int i = 0; i < 8; ++i) header.push_back(char((v >> (8 * i)) & 0xff));
  };
  const uint64_t points = (uint64_t(64) << 20) / 12;
  u64(1), u64(points * 12), u64(0), u64(packed_size);
  const std::string inflating =
      "<VTKFile type=\"UnstructuredGrid\" header_type=\"UInt64\" "
      "compressor=\"vtkZLibDataCompressor\"><UnstructuredGrid><Piece NumberOfPoints=\"" +
      std::to_string(points) +
      "\" NumberOfCells=\"0\"><Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" "
      "format=\"appended\" offset=\"0\"/></Points></Piece></UnstructuredGrid>"
      "<AppendedData encoding=\"raw\">_" +
      header + std::string(reinterpret_cast<const char*>(packed.data()), packed_size) +
      "</AppendedData></VTKFile>";
  std::string elements = "<VTKFile type=\"UnstructuredGrid\">";
  while (elements.size() < (size_t(1) << 20)) elements += "<a/><a/><a/><a/><a/><a/><a/><a/>";
  elements += "</VTKFile>";
  const std::string* const inputs[] = {&inflating, &elements};
  for (const std::string* input : inputs) {
    testing::internal::CaptureStderr();
    vtu(reinterpret_cast<const uint8_t*>(input->data()), input->size());
    testing::internal::GetCapturedStderr();
  }
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzSmoke, testing::ValuesIn(targets()),
                         [](const testing::TestParamInfo<Target>& target) {
                           return std::string(target.param.name);
                         });

}  // namespace
}  // namespace pray::fuzz
