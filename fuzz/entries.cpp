#include "fuzz/entries.h"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>

#include "cluster/messages.h"
#include "cluster/span_codec.h"
#include "io/image.h"
#include "mesh/loaders.h"
#include "mesh/mesh.h"
#include "mesh/mesh_codec.h"
#include "optics/transfer_function.h"
#include "tiling/quadtree.h"
#include "util/memory.h"

// A broken promise: report it and abort, which the fuzzer records as a crash.
#define PRAY_FUZZ_CHECK(cond)                                                             \
  do {                                                                                    \
    if (!(cond)) {                                                                        \
      std::fprintf(stderr, "fuzz check failed: %s (%s:%d)\n", #cond, __FILE__, __LINE__); \
      std::abort();                                                                       \
    }                                                                                     \
  } while (false)

namespace pray::fuzz {
namespace {

// The labels inputs are named by in messages.
constexpr const char* kOffLabel = "fuzz.off";
constexpr const char* kVtkLabel = "fuzz.vtk";
constexpr const char* kVtuLabel = "fuzz.vtu";
constexpr const char* kNodeLabel = "fuzz.node";
constexpr const char* kEleLabel = "fuzz.ele";
constexpr const char* kMeshLabel = "fuzz-mesh";

// An error is one line of printable text (no terminal control bytes from a
// hostile file) that names the input.
void check_message(const std::exception& e, std::string_view label, bool at_start = true) {
  const std::string_view m = e.what();
  for (const char c : m) PRAY_FUZZ_CHECK(!(static_cast<unsigned char>(c) < 0x20 || c == 0x7f));
  PRAY_FUZZ_CHECK(at_start ? m.rfind(std::string(label) + ": ", 0) == 0
                           : m.find(label) != std::string_view::npos);
}

// What build_mesh promises of a mesh it accepts: ids in range, neighbour
// links that point back, boundary faces exactly the unlinked ones, finite
// positions and scalars normalised to [0, 1].
void check_mesh(const TetMesh& m) {
  const auto ntets = int64_t(m.tets.size()), nverts = int64_t(m.vertices.size());
  PRAY_FUZZ_CHECK(ntets > 0 && nverts > 0);
  size_t unlinked = 0;
  for (int64_t t = 0; t < ntets; ++t)
    for (int f = 0; f < 4; ++f) {
      const PrayTet& tet = m.tets[size_t(t)];
      PRAY_FUZZ_CHECK(tet.v[f] >= 0 && tet.v[f] < nverts);
      const int32_t n = tet.n[f];
      if (n < 0) {
        ++unlinked;
        continue;
      }
      PRAY_FUZZ_CHECK((n >> 2) < ntets);
      PRAY_FUZZ_CHECK(m.tets[size_t(n >> 2)].n[n & 3] == int32_t((t << 2) | f));
    }
  PRAY_FUZZ_CHECK(unlinked == m.external_faces.size());
  for (const Vertex& v : m.vertices) {
    PRAY_FUZZ_CHECK(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z));
    PRAY_FUZZ_CHECK(v.s >= 0.0f && v.s <= 1.0f);
  }
  // Cell data: a normalised scalar per tet.
  PRAY_FUZZ_CHECK(m.tet_scalar.empty() || m.tet_scalar.size() == m.tets.size());
  for (const float s : m.tet_scalar) PRAY_FUZZ_CHECK(s >= 0.0f && s <= 1.0f);
  PRAY_FUZZ_CHECK(std::isfinite(m.radius));
}

// build_mesh as `pray render` runs it, and, when that refuses the mesh, as
// `--repair` and `pray info` (lenient) run it.
void build_all_ways(const RawMesh& raw, std::string_view label) {
  try {
    check_mesh(build_mesh(raw));
    return;
  } catch (const InputError& e) {
    check_message(e, label);
  }
  for (const BuildOptions options : {BuildOptions{true, false}, BuildOptions{false, true}}) {
    try {
      check_mesh(build_mesh(raw, options));
    } catch (const InputError& e) {
      check_message(e, label);
    }
  }
}

std::string_view as_text(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// The readers that take a path (transfer functions, images) read the input
// from an in-memory file, rewritten for every input.
class ScratchFile {
 public:
  ScratchFile() : fd_(memfd_create("pray-fuzz", MFD_CLOEXEC)) {
    if (fd_ < 0) throw std::runtime_error("memfd_create failed");
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  ~ScratchFile() { ::close(fd_); }
  const std::string& write(const uint8_t* data, size_t size) {
    PRAY_FUZZ_CHECK(::ftruncate(fd_, 0) == 0);
    size_t done = 0;
    while (done < size) {
      const ssize_t n = ::pwrite(fd_, data + done, size - done, off_t(done));
      PRAY_FUZZ_CHECK(n > 0);
      done += size_t(n);
    }
    return path_;
  }

 private:
  int fd_;
  std::string path_;
};

ScratchFile& scratch() {
  static ScratchFile file;
  return file;
}

// --- the mesh decoder of the `mesh` target --------------------------------------------------

// Coordinates and scalars on a small lattice, so that shared faces, coplanar
// and flat cells are common, with a few hostile values mixed in.
float lattice_value(uint8_t b) {
  static const float kSpecial[16] = {std::numeric_limits<float>::quiet_NaN(),
                                     std::numeric_limits<float>::infinity(),
                                     -std::numeric_limits<float>::infinity(),
                                     FLT_MAX,
                                     -FLT_MAX,
                                     FLT_MIN,
                                     std::numeric_limits<float>::denorm_min(),
                                     -0.0f,
                                     1e-7f,
                                     1e7f,
                                     0.1f,
                                     1e30f,
                                     -1e30f,
                                     FLT_MAX / 2,
                                     0.25f,
                                     1.0f};
  return b >= 0xF0 ? kSpecial[b - 0xF0] : float(b % 8) * 0.5f;
}

// Vertex ids: mostly in range, a few just or far outside it.
int32_t vertex_id(uint8_t b, int32_t nverts) {
  const int32_t kSpecial[4] = {-1, nverts, std::numeric_limits<int32_t>::max(),
                               std::numeric_limits<int32_t>::min()};
  return b >= 0xFC ? kSpecial[b - 0xFC] : int32_t(b % nverts);
}

// byte 0: vertices - 1 (mod 32); byte 1: flags (1: scalars, 2: source lines);
// 3 bytes per vertex; with scalars 1 byte per vertex; then cells: a byte with
// bit 0 set starts a hexahedron (8 ids), clear a tetrahedron (4 ids).
RawMesh decode_raw_mesh(const uint8_t* data, size_t size) {
  RawMesh raw;
  raw.source = kMeshLabel;
  if (size < 2) return raw;
  const auto nverts = int32_t(1 + data[0] % 32);
  const uint8_t flags = data[1];
  size_t at = 2;
  const auto next = [&] { return at < size ? data[at++] : uint8_t(0); };
  for (int32_t v = 0; v < nverts; ++v) {
    const float x = lattice_value(next()), y = lattice_value(next()), z = lattice_value(next());
    raw.xyz.insert(raw.xyz.end(), {x, y, z});
  }
  if (flags & 1) {
    for (int32_t v = 0; v < nverts; ++v) raw.scalar.push_back(lattice_value(next()));
    raw.field = "s";
  }
  while (at < size) {
    const bool hex = data[at] & 1;
    const size_t n = hex ? 8 : 4;
    const int64_t record = (flags & 2) ? int64_t(at) : -1;
    if (size - at - 1 < n) break;
    ++at;
    std::array<int32_t, 8> ids{};
    for (size_t k = 0; k < n; ++k) ids[k] = vertex_id(data[at++], nverts);
    if (hex) {
      raw.add_hexahedron(ids, record);
    } else {
      raw.tets.insert(raw.tets.end(), ids.begin(), ids.begin() + 4);
      if (record >= 0) raw.tet_record.push_back(record);
    }
  }
  return raw;
}

}  // namespace

int off(const uint8_t* data, size_t size) {
  try {
    build_all_ways(parse_off(kOffLabel, as_text(data, size)), kOffLabel);
  } catch (const InputError& e) {
    check_message(e, kOffLabel);
  }
  return 0;
}

int vtk(const uint8_t* data, size_t size) {
  try {
    const RawMesh raw = parse_vtk(kVtkLabel, as_text(data, size));
    PRAY_FUZZ_CHECK(raw.scalar.empty() || raw.scalar.size() == raw.vertex_count());
    build_all_ways(raw, kVtkLabel);
    // A file that loads: select a field by name too (its error lists the file's names).
    parse_vtk(kVtkLabel, as_text(data, size), "pressure");
  } catch (const InputError& e) {
    check_message(e, kVtkLabel);
  }
  return 0;
}

HeapWatch& heap_watch() {
  static HeapWatch watch;
  return watch;
}

uint64_t vtu_budget(size_t size) {
  return 2 * uint64_t(size) + (uint64_t(64) << 10);
}

uint64_t heap_bound(size_t size) {
  return 4 * vtu_budget(size) + kAllocationReadEvery + (uint64_t(256) << 10);
}

namespace {

// parse_vtu under vtu_budget(size): refused or read, never holding more than
// heap_bound(size) (checked where the harness watches the heap).
void vtu_within_budget(const uint8_t* data, size_t size) {
  const char* before = std::getenv("PRAY_MEMORY_LIMIT");
  const std::string saved = before ? before : "";
  ::setenv("PRAY_MEMORY_LIMIT", std::to_string(vtu_budget(size)).c_str(), 1);
  HeapWatch& watch = heap_watch();
  const uint64_t base = watch.in_use ? watch.in_use() : 0;
  if (watch.reset) watch.reset();
  try {
    parse_vtu(kVtuLabel, as_text(data, size));
  } catch (const InputError& e) {
    check_message(e, kVtuLabel);
  }
  if (before)
    ::setenv("PRAY_MEMORY_LIMIT", saved.c_str(), 1);
  else
    ::unsetenv("PRAY_MEMORY_LIMIT");
  if (watch.peak) {
    const uint64_t held = watch.peak() - std::min(base, watch.peak());
    if (held > heap_bound(size))
      std::fprintf(stderr, "the budgeted parse held %llu bytes, more than %llu\n",
                   static_cast<unsigned long long>(held),
                   static_cast<unsigned long long>(heap_bound(size)));
    PRAY_FUZZ_CHECK(held <= heap_bound(size));
  }
}

}  // namespace

int vtu(const uint8_t* data, size_t size) {
  vtu_within_budget(data, size);
  try {
    const RawMesh raw = parse_vtu(kVtuLabel, as_text(data, size));
    PRAY_FUZZ_CHECK(raw.scalar.empty() || raw.scalar.size() == raw.vertex_count());
    PRAY_FUZZ_CHECK(raw.cell_scalar.empty() || raw.cell_scalar.size() == raw.tet_count());
    build_all_ways(raw, kVtuLabel);
    // A file that loads: a named field (point or cell), averaged onto the
    // points, with every array's summary (pray info).
    FieldRequest request;
    request.name = "pressure";
    request.cell_to_point = true;
    request.list_arrays = true;
    const RawMesh named = parse_vtu(kVtuLabel, as_text(data, size), request);
    PRAY_FUZZ_CHECK(named.cell_scalar.empty());
    PRAY_FUZZ_CHECK(named.scalar.empty() || named.scalar.size() == named.vertex_count());
  } catch (const InputError& e) {
    check_message(e, kVtuLabel);
  }
  return 0;
}

int tetgen(const uint8_t* data, size_t size) {
  const std::string_view text = as_text(data, size);
  const size_t split = std::min(text.find('\0'), text.size());
  const std::string_view node = text.substr(0, split), ele = text.substr(std::min(split + 1, size));
  try {
    build_all_ways(parse_tetgen(kNodeLabel, node, kEleLabel, ele), kEleLabel);
  } catch (const InputError& e) {
    const std::string_view m = e.what();
    check_message(e, m.rfind(kNodeLabel, 0) == 0 ? kNodeLabel : kEleLabel);
  }
  return 0;
}

int mesh(const uint8_t* data, size_t size) {
  build_all_ways(decode_raw_mesh(data, size), kMeshLabel);
  return 0;
}

int tf(const uint8_t* data, size_t size) {
  const std::string& path = scratch().write(data, size);
  try {
    const TransferFunction t = load_transfer_function(path);
    PRAY_FUZZ_CHECK(t.size() >= 1 && t.size() <= 256);
    for (const float v : t.packed(1.0)) PRAY_FUZZ_CHECK(std::isfinite(v));
  } catch (const InputError& e) {
    check_message(e, path);
  }
  return 0;
}

int image(const uint8_t* data, size_t size) {
  const std::string& path = scratch().write(data, size);
  try {
    const Image im = read_image(path);
    PRAY_FUZZ_CHECK(im.width > 0 && im.height > 0);
    PRAY_FUZZ_CHECK(im.rgba.size() == size_t(im.width) * size_t(im.height) * 4);
    compare_images(im, im);
  } catch (const std::runtime_error& e) {
    check_message(e, path, /*at_start=*/false);  // "cannot read <path>: ..."
  }
  return 0;
}

namespace {

// The colours a sub-image carries, equal as values (NaN equal to NaN; -0
// and +0 equal: an all-zero pixel is not sent, and the frame starts at +0).
bool same_pixels(const FrameBuffers& a, const FrameBuffers& b) {
  const auto same = [](float x, float y) { return x == y || (std::isnan(x) && std::isnan(y)); };
  for (size_t i = 0; i < a.image.rgba.size(); ++i)
    if (!same(a.image.rgba[i], b.image.rgba[i])) return false;
  return true;
}

}  // namespace

// byte 0: format (mod 3), path cost (bit 2) and the warp's fields (bit 3);
// bytes 1-4: width and height
// - 1 (mod 64, little-endian pairs); then the encoded spans.
int spans(const uint8_t* data, size_t size) {
  if (size < 5) return 0;
  SpanCodecOptions options;
  options.format = PixelFormat(data[0] % 3);
  options.path_cost = (data[0] & 4) != 0;
  options.warp = (data[0] & 8) != 0;
  options.background = {0.25f, 0.5f, 1.0f};
  const int width = 1 + (data[1] | data[2] << 8) % 64, height = 1 + (data[3] | data[4] << 8) % 64;
  FrameBuffers decoded;
  decoded.resize(width, height);
  try {
    const size_t written = decode_spans(data + 5, size - 5, options, decoded);
    PRAY_FUZZ_CHECK(written * pixel_record_bytes(options) <= size - 5);
  } catch (const std::runtime_error& e) {
    check_message(e, "bad sub-image");
    return 0;
  }
  // Lossless: what was decoded encodes and decodes to the same pixels.
  std::vector<uint8_t> again;
  encode_spans(decoded, {Tile{0, 0, width, height}}, options, again);
  FrameBuffers twice;
  twice.resize(width, height);
  decode_spans(again.data(), again.size(), options, twice);
  PRAY_FUZZ_CHECK(same_pixels(decoded, twice));
  return 0;
}

namespace {

// What decode_plan promises of a plan's quadtree: a walk from the root ends
// after visiting each node at most once, and the leaders' restriction of it
// to their devices' tiles (restrict_quadtree, which appended forever on a
// node that was its own child) is a tree of no more nodes.
void walk_plan_tree(const RankPlan& plan) {
  const auto& nodes = plan.quadtree.nodes;
  if (nodes.empty()) return;
  size_t visited = 0;
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const int at = stack.back();
    stack.pop_back();
    PRAY_FUZZ_CHECK(++visited <= nodes.size());
    for (const int c : nodes[size_t(at)].child)
      if (c >= 0) stack.push_back(c);
  }
  for (const auto& list : plan.device_tiles)
    PRAY_FUZZ_CHECK(restrict_quadtree(plan.quadtree, list).nodes.size() <= nodes.size());
}

}  // namespace

// byte 0 (mod 3): a plan, a result or a mesh; the rest: the message.
int messages(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int kind = data[0] % 3;
  try {
    if (kind == 0) walk_plan_tree(decode_plan(data + 1, size - 1));
    if (kind == 1) decode_result(data + 1, size - 1);
    if (kind == 2) pray::decode_mesh(data + 1, size - 1);  // mesh/mesh_codec.h
  } catch (const std::runtime_error& e) {
    check_message(e, kind == 0 ? "bad plan" : kind == 1 ? "bad result" : "bad mesh");
  }
  return 0;
}

const std::vector<Target>& targets() {
  static const std::vector<Target> all = {
      {"off", off}, {"vtk", vtk},     {"vtu", vtu},     {"tetgen", tetgen},    {"mesh", mesh},
      {"tf", tf},   {"image", image}, {"spans", spans}, {"messages", messages}};
  return all;
}

}  // namespace pray::fuzz
