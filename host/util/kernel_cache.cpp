#include "util/kernel_cache.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace pray {
namespace {

// Bytes of a file or of a buffer, read by range: the checks read headers
// only, never a whole kernel binary.
class Bytes {
 public:
  virtual ~Bytes() = default;
  virtual uint64_t size() const = 0;
  // Fills out[0, n) from offset `at`; false when the range is not all there.
  virtual bool read(uint64_t at, size_t n, unsigned char* out) const = 0;
};

class BufferBytes final : public Bytes {
 public:
  explicit BufferBytes(std::string_view b) : b_(b) {}
  uint64_t size() const override { return b_.size(); }
  bool read(uint64_t at, size_t n, unsigned char* out) const override {
    if (at > b_.size() || n > b_.size() - at) return false;
    std::memcpy(out, b_.data() + at, n);
    return true;
  }

 private:
  std::string_view b_;
};

class FileBytes final : public Bytes {
 public:
  FileBytes(int fd, uint64_t size) : fd_(fd), size_(size) {}
  uint64_t size() const override { return size_; }
  bool read(uint64_t at, size_t n, unsigned char* out) const override {
    if (at > size_ || n > size_ - at) return false;
    size_t done = 0;
    while (done < n) {
      const ssize_t got = ::pread(fd_, out + done, n - done, off_t(at + done));
      if (got <= 0) return false;
      done += size_t(got);
    }
    return true;
  }

 private:
  int fd_;
  uint64_t size_;
};

uint64_t little(const unsigned char* p, size_t n) {
  uint64_t v = 0;
  for (size_t i = n; i-- > 0;) v = (v << 8) | p[i];
  return v;
}

// LLVM's bitstream: bits taken from the least significant end of each byte.
struct Bits {
  const unsigned char* p;
  size_t size_bits;
  size_t pos = 0;
  bool ok = true;
  uint64_t fixed(unsigned width) {
    uint64_t v = 0;
    for (unsigned i = 0; i < width; ++i, ++pos) {
      if (pos >= size_bits) {
        ok = false;
        return 0;
      }
      v |= uint64_t((p[pos / 8] >> (pos % 8)) & 1) << i;
    }
    return v;
  }
  uint64_t vbr(unsigned width) {
    uint64_t v = 0;
    for (unsigned shift = 0; ok && shift < 64; shift += width - 1) {
      const uint64_t chunk = fixed(width);
      v |= (chunk & ((uint64_t(1) << (width - 1)) - 1)) << shift;
      if (!(chunk >> (width - 1))) return v;
    }
    ok = false;
    return v;
  }
};

std::string bitcode_problem(const Bytes& file, uint64_t begin, uint64_t end, int depth) {
  unsigned char head[8];
  if (end - begin < 4 || !file.read(begin, 4, head))
    return "truncated: " + std::to_string(end - begin) + " bytes";
  if (little(head, 4) == 0x0B17C0DE && depth == 0) {  // the wrapper: magic, version, offset, size
    unsigned char w[20];
    if (!file.read(begin, 20, w)) return "truncated wrapper header";
    const uint64_t offset = little(w + 8, 4), size = little(w + 12, 4);
    if (offset > end - begin || size > end - begin - offset)
      return "its wrapper names " + std::to_string(size) + " bytes at " + std::to_string(offset) +
             ", past the file's " + std::to_string(end - begin);
    return bitcode_problem(file, begin + offset, begin + offset + size, 1);
  }
  if (!(head[0] == 'B' && head[1] == 'C' && head[2] == 0xC0 && head[3] == 0xDE))
    return "not LLVM bitcode (no 'BC' 0xC0DE magic)";
  // Top-level blocks, abbreviation width 2: [ENTER_SUBBLOCK = 1, block id
  // vbr8, new width vbr4, align to 32 bits, length in 32-bit words, body].
  uint64_t at = begin + 4;
  int blocks = 0;
  // LLVM writes (IDENTIFICATION,) MODULE, (SYMTAB,) STRTAB: a file cut on a
  // block's edge lacks the last.
  bool module = false, strtab = false;
  constexpr uint64_t kModule = 8, kStrtab = 23;
  const auto complete = [&]() -> std::string {
    if (!module) return "no module block";
    if (!strtab) return "truncated: no string table after the module";
    return "";
  };
  while (at < end) {
    unsigned char h[24] = {};
    const size_t n = size_t(std::min<uint64_t>(sizeof h, end - at));
    if (!file.read(at, n, h)) return "unreadable at byte " + std::to_string(at - begin);
    Bits bits{h, n * 8};
    const uint64_t abbrev = bits.fixed(2);
    if (bits.ok && abbrev == 0 && blocks > 0) {
      // Padding after the last block: zero bits to the end.
      for (uint64_t z = at; z < end; z += sizeof h) {
        const size_t m = size_t(std::min<uint64_t>(sizeof h, end - z));
        if (!file.read(z, m, h)) return "unreadable at byte " + std::to_string(z - begin);
        if (!std::all_of(h, h + m, [](unsigned char c) { return c == 0; }))
          return "bytes after the last block at byte " + std::to_string(at - begin);
      }
      return complete();
    }
    if (!bits.ok || abbrev != 1)
      return "no block at byte " + std::to_string(at - begin) + " of " +
             std::to_string(end - begin);
    const uint64_t id = bits.vbr(8);
    bits.vbr(4);  // the abbreviation width inside it
    module = module || id == kModule;
    strtab = strtab || (module && id == kStrtab);
    bits.pos = (bits.pos + 31) / 32 * 32;
    const uint64_t words = bits.fixed(32);
    if (!bits.ok) return "truncated: a block header at byte " + std::to_string(at - begin);
    const uint64_t body = at + bits.pos / 8;
    if (words > (end - body) / 4)
      return "truncated: a block of " + std::to_string(4 * words) + " bytes at byte " +
             std::to_string(body - begin) + " ends past the file's " + std::to_string(end - begin);
    at = body + 4 * words;
    ++blocks;
  }
  return complete();
}

std::string elf_problem(const Bytes& file) {
  unsigned char h[64];
  if (file.size() < 52 || !file.read(0, std::min<uint64_t>(64, file.size()), h))
    return "truncated: " + std::to_string(file.size()) + " bytes";
  if (!(h[0] == 0x7f && h[1] == 'E' && h[2] == 'L' && h[3] == 'F')) return "not an ELF file";
  const bool wide = h[4] == 2;
  if ((h[4] != 1 && h[4] != 2) || h[5] != 1) return "";  // big-endian: not this host's, unchecked
  if (wide && file.size() < 64) return "truncated: " + std::to_string(file.size()) + " bytes";
  const uint64_t size = file.size();
  const uint64_t phoff = wide ? little(h + 0x20, 8) : little(h + 0x1C, 4);
  const uint64_t shoff = wide ? little(h + 0x28, 8) : little(h + 0x20, 4);
  const uint64_t phentsize = little(h + (wide ? 0x36 : 0x2A), 2);
  const uint64_t phnum = little(h + (wide ? 0x38 : 0x2C), 2);
  const uint64_t shentsize = little(h + (wide ? 0x3A : 0x2E), 2);
  const uint64_t shnum = little(h + (wide ? 0x3C : 0x30), 2);
  const auto inside = [&](uint64_t off, uint64_t n) { return off <= size && n <= size - off; };
  if (!inside(phoff, phentsize * phnum))
    return "truncated: its program headers end past the file's " + std::to_string(size) + " bytes";
  if (!inside(shoff, shentsize * shnum))
    return "truncated: its section headers end past the file's " + std::to_string(size) + " bytes";
  for (uint64_t i = 0; i < phnum; ++i) {
    unsigned char ph[56];
    const uint64_t n = std::min<uint64_t>(phentsize, sizeof ph);
    if (n < (wide ? 48u : 32u) || !file.read(phoff + i * phentsize, size_t(n), ph))
      return "a program header is unreadable";
    const uint64_t offset = wide ? little(ph + 8, 8) : little(ph + 4, 4);
    const uint64_t filesz = wide ? little(ph + 32, 8) : little(ph + 16, 4);
    if (!inside(offset, filesz))
      return "truncated: segment " + std::to_string(i) + " ends past the file's " +
             std::to_string(size) + " bytes";
  }
  for (uint64_t i = 0; i < shnum; ++i) {
    unsigned char sh[64];
    const uint64_t n = std::min<uint64_t>(shentsize, sizeof sh);
    if (n < (wide ? 40u : 24u) || !file.read(shoff + i * shentsize, size_t(n), sh))
      return "a section header is unreadable";
    const uint64_t type = little(sh + 4, 4);
    const uint64_t offset = wide ? little(sh + 24, 8) : little(sh + 16, 4);
    const uint64_t bytes = wide ? little(sh + 32, 8) : little(sh + 20, 4);
    constexpr uint64_t kNoBits = 8;  // SHT_NOBITS (.bss): no bytes in the file
    if (type != kNoBits && !inside(offset, bytes))
      return "truncated: section " + std::to_string(i) + " ends past the file's " +
             std::to_string(size) + " bytes";
  }
  return "";
}

// The problem of one cache file, or "".
std::string file_problem(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  const bool bitcode = ext == ".bc", elf = ext == ".so";
  if (!bitcode && !elf) return "";
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return std::string("cannot be read: ") + std::strerror(errno);
  struct stat st {};
  std::string problem;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
    problem = "not a regular file";
  else if (uint64_t(st.st_size) > (uint64_t(256) << 20))
    problem = "larger than 256 MiB";
  else {
    const FileBytes bytes(fd, uint64_t(st.st_size));
    problem = bitcode ? bitcode_problem(bytes, 0, bytes.size(), 0) : elf_problem(bytes);
  }
  ::close(fd);
  return problem;
}

}  // namespace

std::string bitcode_problem(std::string_view bytes) {
  const BufferBytes b(bytes);
  return bitcode_problem(b, 0, b.size(), 0);
}

std::string elf_problem(std::string_view bytes) {
  return elf_problem(BufferBytes(bytes));
}

std::vector<std::string> remove_damaged_kernel_cache_entries(const std::string& cache) {
  namespace fs = std::filesystem;
  std::vector<std::string> removed;
  std::error_code ec;
  // <cache>/<xx>/<hash>/: PoCL's layout; anything else in the folder is left alone.
  for (const auto& group : fs::directory_iterator(cache, ec)) {
    std::error_code gec;
    if (!group.is_directory(gec) || group.is_symlink(gec)) continue;
    for (const auto& entry : fs::directory_iterator(group.path(), gec)) {
      std::error_code eec;
      if (!entry.is_directory(eec) || entry.is_symlink(eec)) continue;
      std::string why;
      for (auto it = fs::recursive_directory_iterator(entry.path(), eec);
           !eec && it != fs::recursive_directory_iterator() && why.empty(); it.increment(eec)) {
        if (it->is_symlink(eec) || !it->is_regular_file(eec)) continue;
        const std::string problem = file_problem(it->path());
        if (!problem.empty())
          why = fs::relative(it->path(), entry.path(), eec).string() + ": " + problem;
      }
      if (why.empty()) continue;
      std::error_code rec;
      fs::remove_all(entry.path(), rec);
      removed.push_back(entry.path().string() + ": " + why +
                        (rec ? " (cannot be removed: " + rec.message() + ")" : ""));
    }
  }
  return removed;
}

}  // namespace pray
