#include "util/memory.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

// InputError: refusing a job that cannot fit is bad input (exit 2), like a bad file.
#include "mesh/mesh.h"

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

uint64_t saturating_add(uint64_t a, uint64_t b) {
  return a > kUnlimited - b ? kUnlimited : a + b;
}

// a * b * c, saturating (the shapes come from user input).
uint64_t product(double a, double b, double c = 1) {
  const double p = std::max(0.0, a) * std::max(0.0, b) * std::max(0.0, c);
  return p >= 1.8e19 ? kUnlimited : uint64_t(p);
}

// --- what the renderer allocates (see estimate_render_memory) ------------------------------

// FrameBuffers (render/frame.h): RGBA floats, steps, path, status, entry face.
constexpr double kFrameBuffersPerPixel = 16 + 4 + 4 + 1 + 4;
// Two CostMaps alive at once (the previous frame's and this one's), each the
// cost and its summed-area table in doubles (tiling/cost_map.h).
constexpr double kCostMapsPerPixel = 2 * (8 + 8);
// Writing the image: 8-bit copy for PNG/PPM, or half floats for EXR.
constexpr double kEncodePerPixel = 8;
// Entries per pixel of an entry list: rays enter a convex mesh once; the
// non-convex scenes re-enter about once more.
constexpr double kEntriesPerPixel = 2;
// std::vector growth by push_back: capacity up to twice the size.
constexpr double kGrowth = 2;
// The OpenCL backend's buffers grow to 1.5x what is asked (GrowBuffer).
constexpr double kClGrowth = 1.5;
// Per batch pixel: device counts, cursor, offsets, RGBA, steps, path, status, entry ...
constexpr double kClDevicePerPixel = 4 + 4 + 4 + 16 + 4 + 4 + 1 + 4;
// ... and the host staging copies of the outputs.
constexpr double kClHostPerPixel = 16 + 4 + 4 + 1 + 4;

}  // namespace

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
  if (const char* limit = std::getenv("PRAY_MEMORY_LIMIT"))
    if (const auto bytes = parse_byte_count(limit)) budget.offer(*bytes, "PRAY_MEMORY_LIMIT");
  return {budget.bytes, budget.source.empty() ? "unknown" : budget.source};
}

MemoryEstimate estimate_render_memory(const RenderShape& s) {
  const double px = double(std::max<int64_t>(s.width, 0)) * double(std::max<int64_t>(s.height, 0));
  const double real = s.double_precision ? 8 : 4;
  const double devices = std::max(1, s.devices);
  const double tets = double(std::max<int64_t>(s.tets, 0));
  const double verts = double(std::max<int64_t>(s.vertices, 0));
  // A well-shaped mesh has about 4 T^(2/3) boundary faces; never more than 4 T.
  const double external = s.external_faces > 0 ? double(s.external_faces)
                                               : std::min(4 * tets, 4 * std::cbrt(tets * tets) + 4);
  // Boundary faces facing the viewer: about half.  VisibleFaces keeps code,
  // box and depth (24 bytes), its sort buffer as much again.
  const double visible = external / 2;
  const double visible_bytes = visible * 48;
  const double tile = s.tile_pixels > 0 ? double(s.tile_pixels) : std::ceil(px / 256);
  // EntryLists (render/projection.h) of `pixels`: offsets, face + depth per
  // entry, and the push_back-grown scratch (pixel, code, depth) per entry.
  const auto entry_lists = [&](double pixels) {
    const double entries = kEntriesPerPixel * pixels;
    return 4 * (pixels + 1) + entries * (4 + real) + kGrowth * entries * (8 + real);
  };

  MemoryEstimate e;
  e.frame = product(px, kFrameBuffersPerPixel + kCostMapsPerPixel + kEncodePerPixel);
  // TetMesh (vertices, tets, boundary faces), screen vertices (4 reals each),
  // visible faces.
  double mesh = 16 * verts + 32 * tets + 4 * external + 4 * real * verts + visible_bytes;
  double per_device = 0;
  if (s.opencl) {
    // The device copies: tets, screen vertices, visible face codes and boxes.
    mesh += 32 * tets + kClGrowth * (4 * real * verts + 20 * visible);
    const double batch = std::min(double(kOpenClBatchPixels), std::ceil(px / devices));
    // the one-pass projection's slots (the per-pixel lists of an overflowing
    // batch are about as large)
    const double entries = std::max(double(kOpenClEntrySlots), kEntriesPerPixel) * batch;
    per_device = batch * (kClGrowth * kClDevicePerPixel + kClHostPerPixel) +
                 kClGrowth * entries * (4 + real) + 2 * 8 * visible;  // + candidates, both sides
  } else {
    per_device = (s.project_all ? 0 : entry_lists(std::min(tile, px))) + 4 * visible;
  }
  e.mesh = product(mesh, 1);
  e.devices =
      saturating_add(product(per_device, devices), s.project_all ? product(entry_lists(px), 1) : 0);
  return e;
}

uint64_t estimate_load_memory(uint64_t file_bytes) {
  // Every format parses into at least half its size (binary VTK with double
  // coordinates: 24 file bytes -> 12 for a point), on top of the bytes.
  return saturating_add(file_bytes, file_bytes / 2);
}

uint64_t estimate_build_memory(int64_t vertices, int64_t tets) {
  // Per tet: raw ids and source line (16 + 8), PrayTet (32), its origin (8)
  // and 4 face records (48).  Per vertex: raw position and scalar (16), the
  // face table's bucket offsets and fill cursors (16), the Vertex (16).
  return product(double(std::max<int64_t>(tets, 0)), 112) +
         product(double(std::max<int64_t>(vertices, 0)), 48);
}

void check_memory(const std::string& who, const std::string& what, uint64_t needed,
                  const AvailableMemory& available) {
  if (needed <= available.bytes) return;
  throw InputError(who + ": " + what + " needs " + format_bytes(needed) + ", " +
                   format_bytes(available.bytes) + " available (" + available.source + ")");
}

void check_render_memory(const RenderShape& shape, const std::string& mesh_label,
                         const AvailableMemory& available) {
  const MemoryEstimate e = estimate_render_memory(shape);
  if (e.total() <= available.bytes) return;
  const bool mesh_larger = e.mesh > e.frame + e.devices;
  const std::string size =
      shape.width == shape.height
          ? "--size " + std::to_string(shape.width)
          : "--width " + std::to_string(shape.width) + " --height " + std::to_string(shape.height);
  check_memory(mesh_larger ? mesh_label : size,
               std::string(mesh_larger ? "the mesh" : "the frame") + " (frame buffers " +
                   format_bytes(e.frame) + ", mesh " + format_bytes(e.mesh) + ", " +
                   std::to_string(std::max(1, shape.devices)) + " device working sets " +
                   format_bytes(e.devices) + ")",
               e.total(), available);
}

}  // namespace pray
