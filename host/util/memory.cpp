#include "util/memory.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

// InputError: refusing a job that cannot fit is bad input (exit 2), like a bad file.
#include "util/error.h"

namespace pray {
namespace {

constexpr uint64_t kUnlimited = UINT64_MAX;

// A small text file (a /proc or /sys entry), or nullopt when unreadable.
std::optional<std::string> read_small_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\n'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\n'))
    s.remove_suffix(1);
  return s;
}

// The value of "key value" (memory.stat) or "Key: value kB" (/proc/meminfo) lines.
std::optional<uint64_t> keyed_value(std::string_view text, std::string_view key) {
  size_t at = 0;
  while (at < text.size()) {
    const size_t end = std::min(text.find('\n', at), text.size());
    std::string_view line = text.substr(at, end - at);
    at = end + 1;
    if (line.substr(0, key.size()) != key) continue;
    line.remove_prefix(key.size());
    if (!line.empty() && line.front() == ':') line.remove_prefix(1);
    if (line.empty() || (line.front() != ' ' && line.front() != '\t')) continue;  // a longer key
    return parse_byte_count(trim(line));
  }
  return std::nullopt;
}

// cgroup v1 reports "no limit" as a huge page-aligned number.
bool is_unlimited(uint64_t limit) {
  return limit >= (uint64_t(1) << 62);
}

struct Budget {
  uint64_t bytes = kUnlimited;
  std::string source;
  void offer(uint64_t b, const std::string& from) {
    if (b < bytes) bytes = b, source = from;
  }
};

// Limit minus usage of one cgroup directory, if it has a limit.  Page cache
// that can be dropped (inactive files) is not counted as used, as `docker
// stats` does.
void offer_cgroup(Budget& budget, const std::string& dir, const char* limit_file,
                  const char* usage_file, const char* inactive_key) {
  const auto limit_text = read_small_file(dir + "/" + limit_file);
  if (!limit_text) return;
  const auto limit = parse_byte_count(trim(*limit_text));
  if (!limit || is_unlimited(*limit)) return;  // "max" or a v1 "no limit"
  uint64_t used = 0;
  if (const auto usage_text = read_small_file(dir + "/" + usage_file))
    used = parse_byte_count(trim(*usage_text)).value_or(0);
  if (const auto stat = read_small_file(dir + "/memory.stat")) {
    const uint64_t inactive = keyed_value(*stat, inactive_key).value_or(0);
    used -= std::min(used, inactive);
  }
  budget.offer(*limit > used ? *limit - used : 0, "cgroup limit " + dir + "/" + limit_file);
}

// This cgroup's directory under `mount` and its ancestors up to the mount.
// Inside a cgroup namespace the path in /proc/self/cgroup may not exist
// under the mount: the mount itself is then this process's cgroup.
std::vector<std::string> cgroup_chain(const std::string& mount, std::string path) {
  std::vector<std::string> dirs;
  if (!read_small_file(mount + path + "/cgroup.procs") && !read_small_file(mount + path + "/tasks"))
    path = "";
  while (true) {
    dirs.push_back(mount + path);
    if (path.empty() || path == "/") break;
    path = path.substr(0, path.find_last_of('/'));
  }
  return dirs;
}

void offer_cgroups(Budget& budget, const std::string& root) {
  const auto membership = read_small_file(root + "/proc/self/cgroup");
  if (!membership) return;
  std::istringstream lines(*membership);
  for (std::string line; std::getline(lines, line);) {
    // "hierarchy-id:controllers:path"; v2 is "0::path".
    const size_t a = line.find(':'), b = a == std::string::npos ? a : line.find(':', a + 1);
    if (b == std::string::npos) continue;
    const std::string controllers = line.substr(a + 1, b - a - 1), path = line.substr(b + 1);
    if (controllers.empty() && line.compare(0, a, "0") == 0) {
      for (const auto& dir : cgroup_chain(root + "/sys/fs/cgroup", path))
        offer_cgroup(budget, dir, "memory.max", "memory.current", "inactive_file");
    } else if (("," + controllers + ",").find(",memory,") != std::string::npos) {
      for (const auto& dir : cgroup_chain(root + "/sys/fs/cgroup/memory", path))
        offer_cgroup(budget, dir, "memory.limit_in_bytes", "memory.usage_in_bytes",
                     "total_inactive_file");
    }
  }
}

// RLIMIT_AS (`ulimit -v`) minus the address space this process maps now
// (/proc/self/statm's first field, in pages): what an allocation may still
// map.  Address space, not resident memory: thread stacks and reserved
// arenas count, as they do against the limit.
void offer_address_space(Budget& budget, const std::string& root) {
  rlimit limit{};
  if (::getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return;
  uint64_t mapped = 0;
  if (const auto statm = read_small_file(root + "/proc/self/statm")) {
    std::istringstream fields(*statm);
    uint64_t pages = 0;
    if (fields >> pages) mapped = pages * uint64_t(::sysconf(_SC_PAGESIZE));
  }
  const uint64_t cap = uint64_t(limit.rlim_cur);
  budget.offer(cap > mapped ? cap - mapped : 0, "RLIMIT_AS, ulimit -v");
}

}  // namespace

uint64_t saturating_add(uint64_t a, uint64_t b) {
  return a > kUnlimited - b ? kUnlimited : a + b;
}

uint64_t saturating_bytes(double a, double b, double c) {
  const double p = std::max(0.0, a) * std::max(0.0, b) * std::max(0.0, c);
  return p >= 1.8e19 ? kUnlimited : uint64_t(p);
}

std::optional<uint64_t> parse_byte_count(std::string_view text) {
  text = trim(text);
  size_t digits = 0;
  while (digits < text.size() &&
         ((text[digits] >= '0' && text[digits] <= '9') || text[digits] == '.'))
    ++digits;
  if (digits == 0) return std::nullopt;
  const std::string number(text.substr(0, digits));
  char* end = nullptr;
  const double value = std::strtod(number.c_str(), &end);
  if (end != number.c_str() + number.size()) return std::nullopt;
  std::string_view unit = trim(text.substr(digits));
  double scale = 1;
  if (!unit.empty()) {
    static constexpr std::string_view kUnits = "KMGTP";
    const char u = char(unit.front() & ~0x20);  // upper case
    const size_t power = kUnits.find(u);
    if (power != std::string_view::npos) {
      scale = std::pow(1024.0, double(power + 1));
      unit.remove_prefix(1);
    }
    if (unit == "iB" || unit == "ib" || unit == "B" || unit == "b") unit = "";
  }
  if (!unit.empty()) return std::nullopt;
  const double bytes = value * scale;
  if (!(bytes < 1.8e19)) return kUnlimited;
  return uint64_t(bytes);
}

std::string format_bytes(uint64_t bytes) {
  if (bytes == kUnlimited) return "unlimited";
  static const char* kUnits[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  if (bytes < 1024) return std::to_string(bytes) + " B";
  double v = double(bytes) / 1024;
  size_t unit = 0;
  while (v >= 1024 && unit + 1 < std::size(kUnits)) v /= 1024, ++unit;
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %s", v, kUnits[unit]);
  return text;
}

AvailableMemory available_memory(const std::string& root) {
  Budget budget;
  if (const auto meminfo = read_small_file(root + "/proc/meminfo"))
    if (const auto bytes = keyed_value(*meminfo, "MemAvailable"))  // "MemAvailable: 123 kB"
      budget.offer(*bytes, "MemAvailable");
  offer_cgroups(budget, root);
  offer_address_space(budget, root);
  if (const char* limit = std::getenv("PRAY_MEMORY_LIMIT"))
    if (const auto bytes = parse_byte_count(limit)) budget.offer(*bytes, "PRAY_MEMORY_LIMIT");
  return {budget.bytes, budget.source.empty() ? "unknown" : budget.source};
}

void check_memory(const std::string& who, const std::string& what, uint64_t needed,
                  const AvailableMemory& available) {
  if (needed <= available.bytes) return;
  throw InputError(who + ": " + what + " needs " + format_bytes(needed) + ", " +
                   format_bytes(available.bytes) + " available (" + available.source + ")");
}

void check_allocation(const std::string& who, const std::string& what, uint64_t bytes) {
  static std::atomic<uint64_t> unread{0};
  if (bytes < kAllocationReadEvery &&
      unread.fetch_add(bytes, std::memory_order_relaxed) + bytes < kAllocationReadEvery)
    return;
  unread.store(0, std::memory_order_relaxed);
  check_memory(who, what, bytes, available_memory());
}

MemoryMeter::MemoryMeter(std::string who, std::string what)
    : who_(std::move(who)), what_(std::move(what)) {}

void MemoryMeter::add(uint64_t bytes) {
  if (!try_add(bytes)) refuse(bytes);
}

bool MemoryMeter::try_add(uint64_t bytes) {
  const uint64_t held = saturating_add(held_, bytes);
  if (held >= kAllocationReadEvery && !read_) {  // the limits, read once it is not small
    available_ = available_memory();
    read_ = true;
  }
  if (read_ && held > available_.bytes) return false;
  held_ = held;
  return true;
}

void MemoryMeter::refuse(uint64_t more) const {
  check_memory(who_, what_, saturating_add(held_, more), read_ ? available_ : available_memory());
  throw std::logic_error("MemoryMeter::refuse: it fits");
}

}  // namespace pray
