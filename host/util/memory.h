// host/util/memory.h — how much memory this process may have, and the check
// that refuses a job that would not fit.
// Owns: available memory (MemAvailable, cgroup v1/v2 limits, RLIMIT_AS,
// PRAY_MEMORY_LIMIT), byte counts as text both ways, check_memory(), the
// check of one allocation that input sized (check_allocation) and the meter
// of a structure that input grows (MemoryMeter).  The estimates of what a
// step allocates live beside the step: estimate_load_memory (mesh/loaders.h),
// estimate_build_memory (mesh/mesh.h), estimate_render_memory
// (render/render_memory.h).
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace pray {

struct AvailableMemory {
  uint64_t bytes = 0;  // what this process may still allocate
  std::string source;  // where the figure comes from, for messages: "MemAvailable", ...
};

// The smallest of: /proc/meminfo MemAvailable; for each cgroup (v2, or v1
// "memory") on the way from this process's cgroup to the root, its limit
// minus its usage (0 when the usage is over the limit), page cache that can
// be dropped not counted as used; RLIMIT_AS (`ulimit -v`) minus the address
// space mapped now; and PRAY_MEMORY_LIMIT (bytes, or with a K/M/G/T suffix:
// an explicit budget, e.g. for a shared node).  `root` prefixes /proc and /sys (tests point it at
// a fake tree).  With nothing readable, the bytes are UINT64_MAX.
AvailableMemory available_memory(const std::string& root = "");

// "123", "64K", "1.5G", "2T" (binary units, optional trailing 'B' or "iB")
// -> bytes; nullopt for anything else, including the cgroup word "max".
std::optional<uint64_t> parse_byte_count(std::string_view text);
// "512 B", "1.0 KiB", "11.2 GiB": one decimal, binary units.
std::string format_bytes(uint64_t bytes);

// Byte counts from shapes that come from user input: a + b and a * b * c
// (negative factors count as 0), both saturating at UINT64_MAX.
uint64_t saturating_add(uint64_t a, uint64_t b);
uint64_t saturating_bytes(double a, double b = 1, double c = 1);

// Throws InputError "<who>: <what> needs <n>, <m> available (<source>)" when
// `needed` exceeds `available`, e.g. "--size 65536: the frame needs 96.0 GiB,
// 11.2 GiB available (MemAvailable)".
void check_memory(const std::string& who, const std::string& what, uint64_t needed,
                  const AvailableMemory& available);

// check_memory of one allocation of `bytes` whose size the input decides,
// before it is made.  The limits are read (from /proc and /sys) for an
// allocation of kAllocationReadEvery or more, and for a smaller one once
// the smaller ones since the last reading add up to that much: many small
// allocations cost one reading and cannot pass the limit unread.
constexpr uint64_t kAllocationReadEvery = uint64_t(1) << 20;
void check_allocation(const std::string& who, const std::string& what, uint64_t bytes);

// A structure that input grows piece by piece (an XML element tree): the
// bytes it holds, counted as it grows, against the memory available when it
// first held kAllocationReadEvery (read then, once: a small structure costs
// no reading of the limits).
class MemoryMeter {
 public:
  MemoryMeter(std::string who, std::string what);
  // `bytes` more held; past the available memory, InputError "<who>: <what>
  // needs <held>, <m> available (<source>)".
  void add(uint64_t bytes);
  // For callers that cannot throw (a C library's allocator): whether
  // `bytes` more fit; if so they are counted, else refuse() says why.
  bool try_add(uint64_t bytes);
  void remove(uint64_t bytes) { held_ -= std::min(held_, bytes); }
  [[noreturn]] void refuse(uint64_t more) const;
  uint64_t held() const { return held_; }

 private:
  std::string who_, what_;
  AvailableMemory available_;
  bool read_ = false;
  uint64_t held_ = 0;
};

}  // namespace pray
