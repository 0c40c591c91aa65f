// host/render/opencl — the opencl backend: kernels/project.cl and
// kernels/traverse.cl on every rendering device (PoCL on CPU cores here),
// tiles enqueued per device in batches.
//
// Per run: one context, programs built once (PoCL caches the binaries), the
// mesh's tetrahedra uploaded once.  Per frame: screen vertices and the visible
// faces uploaded once (shared by all devices of the context); then every
// device, on its own host thread and queue, takes its tile list in batches of
// at most kBatchPixels pixels: candidates (host: faces-per-tile or
// faces-per-quadtree) -> fill fixed entry slots (or, when a pixel has more
// than kEntrySlots entries, count -> scan -> fill per-pixel lists) ->
// traverse -> read back.
// With --projection all the host projects every visible face over the whole
// screen once, sequentially (the traditional scheme), and each batch gets
// its slice of those lists.
#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>

#include "render/backend.h"
#include "render/opencl/batch.h"
#include "render/opencl/cl_runtime.h"
#include "render/projection.h"
#include "render/tile_worker.h"
#include "render/traverse_params.h"
#include "util/fault.h"
#include "util/log.h"
#include "util/parallel.h"
#include "util/timer.h"

extern const char* pray_kernel_source(const char* name);

namespace pray {
namespace {

using cl_runtime::guard;
constexpr size_t kBatchPixels = size_t(kOpenClBatchPixels);  // batch.h
constexpr int kEntrySlots = kOpenClEntrySlots;               // batch.h
constexpr int kScanChunk = 256;
// Work-group size of every kernel.  PoCL's own choice for these divergent,
// loop-heavy kernels is a few huge work-groups on its pthread device, which
// leaves cores idle; 64 keeps every core busy
// (docs/benchmarks/throughput/NOTES.md).
constexpr size_t kLocal = 64;
// pray_traverse_lanes (kernels/shared/lanes.h): kLaneGroups vectors of the
// device's native float width (lane_width) side by side, a work-item walking
// the pixels of kLaneItemGroups entries of group_tile (its lanes refilled
// from them: the fewer, the longer its last rays walk alone).
constexpr int kLaneGroups = 2;
constexpr size_t kLaneItemGroups = 16;
// Counters per work-group of the traversal kernels (PRAY_GROUP_COUNTS).
constexpr size_t kGroupCounts = 3;

size_t round_up(size_t n, size_t to) {
  return (n + to - 1) / to * to;
}

// A buffer that grows (never shrinks) to the bytes asked for.
struct GrowBuffer {
  cl::Buffer buffer;
  size_t bytes = 0;
  const cl::Buffer& ensure(const cl::Context& ctx, size_t need,
                           cl_mem_flags flags = CL_MEM_READ_WRITE) {
    need = std::max<size_t>(need, 16);
    if (need > bytes) {
      bytes = need + need / 2;
      buffer = guard([&] { return cl::Buffer(ctx, flags, bytes); });
    }
    return buffer;
  }
};

// A kernel's arguments in order: the list stated once, where it is set.
// A NullBuffer is an absent buffer (a null pointer in the kernel).
struct NullBuffer {};
inline void set_arg(cl::Kernel& k, cl_uint i, const NullBuffer&) {
  k.setArg(i, sizeof(cl_mem), nullptr);
}
template <class T>
void set_arg(cl::Kernel& k, cl_uint i, const T& value) {
  k.setArg(i, value);
}
template <class... Args>
void set_args(cl::Kernel& k, const Args&... args) {
  cl_uint i = 0;
  (set_arg(k, i++, args), ...);
}

// The lanes' vector width (PRAY_LANE_WIDTH, OpenClOptions::lane_width): 4,
// 8 or 16 floats, by default the devices' narrowest native float vector.
int lane_width(int asked, const std::vector<cl::Device>& devices) {
  cl_uint width = 16;
  if (asked == 0)
    if (const char* v = std::getenv("PRAY_OPENCL_LANE_WIDTH")) asked = std::atoi(v);
  if (asked > 0) {
    width = cl_uint(asked);
  } else {
    for (const auto& d : devices)
      width = std::min(width, d.getInfo<CL_DEVICE_NATIVE_VECTOR_WIDTH_FLOAT>());
  }
  return width >= 16 ? 16 : width >= 8 ? 8 : 4;
}

// The lanes' build options (kernels/traverse.cl).
std::string lane_options(int width) {
  return " -DPRAY_LANE_WIDTH=" + std::to_string(width) +
         " -DPRAY_LANE_GROUPS=" + std::to_string(kLaneGroups) +
         " -DPRAY_LANE_ITEM_GROUPS=" + std::to_string(kLaneItemGroups);
}

// Outputs of a batch mapped for reading, unmapped once copied (before its
// slot's next batch is staged, the queue being in order).  On a CPU device
// the map is the buffer's own memory: the batch is copied once, into the
// frame.
struct MappedOutputs {
  cl::CommandQueue& q;
  std::vector<std::pair<const cl::Buffer*, void*>> maps;
  template <class T>
  const T* map(const cl::Buffer& b, size_t count, cl::Event* done = nullptr) {
    void* p = q.enqueueMapBuffer(b, CL_FALSE, CL_MAP_READ, 0,
                                 std::max<size_t>(count, 1) * sizeof(T), nullptr, done);
    maps.emplace_back(&b, p);
    return static_cast<const T*>(p);
  }
  explicit MappedOutputs(cl::CommandQueue& queue) : q(queue) {}
  MappedOutputs(const MappedOutputs&) = delete;
  MappedOutputs& operator=(const MappedOutputs&) = delete;
  void unmap() {
    while (!maps.empty()) {
      q.enqueueUnmapMemObject(*maps.back().first, maps.back().second);
      maps.pop_back();
    }
  }
  ~MappedOutputs() {  // on the way out of a failed batch: the error already travels
    try {
      unmap();
    } catch (...) {
    }
  }
};

// The padded shape of a staged batch.
struct BatchShape {
  size_t pixels = 0;  // work-groups x kLocal
  size_t groups = 0;
};

// One batch's buffers on the device and its staging on the host.  A device
// has two: while it traverses one batch, the host stages the next and copies
// the one before into the frame.
struct BatchSlot {
  GrowBuffer tile_rect, tile_base, group_tile, cand_face, cand_tile, cand_first, counts, offsets,
      cursor, chunk_sum, total, overflow, entry_face, entry_depth, outputs, piece_counts;
  // host staging, reused
  std::vector<cl_int4> rects;
  std::vector<cl_int> bases, group_tiles, cand_f, cand_t, cand_firsts;
  // a traversed batch waiting to be copied into the frame: its tiles
  // (positions in the device's list), shape and mapped outputs
  std::vector<int> batch;
  BatchShape shape;
  std::unique_ptr<MappedOutputs> mapped;
  const cl_uint* words = nullptr;         // the outputs (PRAY_OUT_* sections)
  const cl_uint* group_counts = nullptr;  // PRAY_GROUP_COUNTS a work-group
  cl::Event ready;                        // the maps done: the batch traversed
};

struct DeviceState {
  cl::CommandQueue queue;
  cl::Kernel count, fill, fill_slots, scan_chunks, scan_sums, scan_write, traverse;
  // a CPU device: the one-pass projection a work-item a tile, no atomics
  // (kernels/project.cl, pray_fill_slots_tiles)
  bool cpu = false;
  cl::Kernel fill_slots_tiles;
  cl::Kernel traverse_lanes;  // float programs only (kernels/traverse.cl)
  std::array<BatchSlot, 2> slots;
  std::vector<std::vector<int32_t>> candidates;  // per tile of the device's list
};

class OpenClBackend final : public Backend {
 public:
  explicit OpenClBackend(const OpenClOptions& options)
      : precision_(options.precision), vector_lanes_(options.vector_lanes) {
    cl_runtime::ensure_kernel_cache_dir();
    devices_ = cl_runtime::discover(options.devices);
    if (devices_.devices.empty())
      throw BackendUnavailable(BackendUnavailable::Reason::NoPlatform,
                               "no OpenCL platform or device found");
    if (precision_ == Precision::Double)
      for (const auto& d : devices_.devices) {
        const std::string ext = d.getInfo<CL_DEVICE_EXTENSIONS>();
        if (ext.find("cl_khr_fp64") == std::string::npos)
          throw InputError("--precision double: device '" + d.getInfo<CL_DEVICE_NAME>() +
                           "' has no cl_khr_fp64");
      }
    std::string opts = "-cl-std=CL1.2";
    if (precision_ == Precision::Double)
      opts += " -DPRAY_USE_DOUBLE";
    else
      opts += lane_options(lane_width(options.lane_width, devices_.devices));
    if (!options.extra_build_options.empty()) opts += " " + options.extra_build_options;
    try {
      project_ =
          cl_runtime::build_program(devices_, "project", pray_kernel_source("project"), opts);
      traverse_ =
          cl_runtime::build_program(devices_, "traverse", pray_kernel_source("traverse"), opts);
    } catch (const cl_runtime::Error& e) {
      throw BackendUnavailable(BackendUnavailable::Reason::BuildFailed,
                               std::string("OpenCL kernels failed to build: ") + e.what());
    }
    guard([&] {
      for (const auto& d : devices_.devices) {
        DeviceState s;
        s.queue = cl::CommandQueue(devices_.context, d);
        s.count = cl::Kernel(project_, "pray_count_entries");
        s.fill = cl::Kernel(project_, "pray_fill_entries");
        s.fill_slots = cl::Kernel(project_, "pray_fill_slots");
        s.fill_slots_tiles = cl::Kernel(project_, "pray_fill_slots_tiles");
        s.cpu = (d.getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_CPU) != 0;
        s.scan_chunks = cl::Kernel(project_, "pray_scan_chunks");
        s.scan_sums = cl::Kernel(project_, "pray_scan_sums");
        s.scan_write = cl::Kernel(project_, "pray_scan_write");
        s.traverse = cl::Kernel(traverse_, "pray_traverse");
        if (precision_ == Precision::Float)
          s.traverse_lanes = cl::Kernel(traverse_, "pray_traverse_lanes");
        // Lanes pay off where a work-item runs as vector code on one core
        // (PoCL's CPU devices); a GPU has its SIMD across work-items already.
        if ((d.getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_CPU) == 0) vector_lanes_ = false;
        states_.push_back(std::move(s));
      }
      return 0;
    });
  }

  std::string name() const override { return "opencl"; }
  int device_count() const override { return int(devices_.devices.size()); }
  std::string device_name(int device) const override { return devices_.names[size_t(device)]; }

  void render(const FrameContext& ctx, const std::vector<Tile>& tiles,
              const std::vector<std::vector<int>>& device_tiles, FrameBuffers& out,
              FrameCounters& counters) override {
    if (ctx.precision != precision_)
      throw std::logic_error("opencl backend built for another precision");
    if (precision_ == Precision::Double)
      run<double>(ctx, tiles, device_tiles, out, counters, screen_d_);
    else
      run<float>(ctx, tiles, device_tiles, out, counters, screen_f_);
  }

 private:
  // One frame on the devices: the frame's buffers, then each device's
  // batches through its two slots (stage, traverse, copy back) as one
  // sequence of enqueues; long because the slots' order is the protocol.
  template <class Real>
  void run(const FrameContext& ctx, const std::vector<Tile>& tiles,
           const std::vector<std::vector<int>>& device_tiles, FrameBuffers& out,
           FrameCounters& counters, std::vector<Real>& screen) {
    const TetMesh& mesh = *ctx.mesh;
    cl::CommandQueue& q0 = states_[0].queue;

    guard([&] {
      if (mesh_id_ != mesh.id) {  // once per run (per mesh)
        // A mesh with no tets (everything culled) still gets a buffer: no
        // kernel reads it, but OpenCL has no empty buffers.
        static const PrayTet kNone{};
        const PrayTet* data = mesh.tets.empty() ? &kNone : mesh.tets.data();
        tets_ = cl::Buffer(devices_.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                           std::max<size_t>(mesh.tets.size(), 1) * sizeof(PrayTet),
                           const_cast<PrayTet*>(data));
        // Cell data: a scalar per tet (kernels/traverse.cl's cell_s).
        tet_scalar_ = mesh.tet_scalar.empty()
                          ? cl::Buffer()
                          : cl::Buffer(devices_.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                                       mesh.tet_scalar.size() * sizeof(float),
                                       const_cast<float*>(mesh.tet_scalar.data()));
        mesh_id_ = mesh.id;
      }
      return 0;
    });

    FrameGeometry<Real> geometry;
    prepare_frame_geometry(ctx, screen, geometry);
    counters.rotation_ms = geometry.rotation_ms;
    const VisibleFaces& faces = geometry.faces;
    const EntryLists<Real>& whole = geometry.whole;
    const bool project_all = geometry.project_all;

    // Per-frame uploads, shared by every device of the context.
    guard([&] {
      sv_.ensure(devices_.context, screen.size() * sizeof(Real), CL_MEM_READ_ONLY);
      q0.enqueueWriteBuffer(sv_.buffer, CL_FALSE, 0, screen.size() * sizeof(Real), screen.data());
      std::vector<cl_int4> boxes(faces.size());
      for (size_t i = 0; i < faces.size(); ++i)
        boxes[i] = {{faces.box[i][0], faces.box[i][1], faces.box[i][2], faces.box[i][3]}};
      face_code_.ensure(devices_.context, faces.size() * sizeof(cl_int), CL_MEM_READ_ONLY);
      face_box_.ensure(devices_.context, faces.size() * sizeof(cl_int4), CL_MEM_READ_ONLY);
      if (!faces.code.empty()) {
        q0.enqueueWriteBuffer(face_code_.buffer, CL_FALSE, 0, faces.size() * sizeof(cl_int),
                              faces.code.data());
        q0.enqueueWriteBuffer(face_box_.buffer, CL_FALSE, 0, boxes.size() * sizeof(cl_int4),
                              boxes.data());
      }
      tf_.ensure(devices_.context, ctx.tf.size() * sizeof(float), CL_MEM_READ_ONLY);
      q0.enqueueWriteBuffer(tf_.buffer, CL_FALSE, 0, ctx.tf.size() * sizeof(float), ctx.tf.data());
      table_.ensure(devices_.context, ctx.preintegration.size() * sizeof(float), CL_MEM_READ_ONLY);
      if (!ctx.preintegration.empty())
        q0.enqueueWriteBuffer(table_.buffer, CL_FALSE, 0, ctx.preintegration.size() * sizeof(float),
                              ctx.preintegration.data());
      q0.finish();
      return 0;
    });

    const size_t ndev = device_tiles.size();
    if (ndev > states_.size()) throw std::logic_error("more device lists than OpenCL devices");
    std::vector<DeviceReport> reports(ndev);
    std::vector<FrameCounters> partial(ndev);
    std::vector<std::exception_ptr> errors(ndev);
    auto work = [&](size_t d) {
      try {
        const auto start = Clock::now();
        reports[d].device = int(d);
        render_device(ctx, faces, project_all ? &whole : nullptr, tiles, device_tiles[d],
                      states_[d], out, partial[d], reports[d],
                      fault_injected("cl", int(d), frames_));  // test hook, util/fault.h
        reports[d].render_ms = ms_since(start);
        reports[d].steps = partial[d].steps;
      } catch (...) {
        errors[d] = std::current_exception();
      }
    };
    const auto t0 = Clock::now();
    run_on_threads(ndev, work);
    throw_if_cancelled(ctx.cancel);  // devices that stopped for it did not fail
    // A device that failed in the middle of the frame: its tiles (some maybe
    // half written) are rendered again on a device that did not fail; with
    // none left the frame fails (and nothing is written as if complete).
    for (size_t d = 0; d < ndev; ++d) {
      if (!errors[d]) continue;
      std::string why;
      try {
        std::rethrow_exception(errors[d]);
      } catch (const std::exception& e) {
        why = e.what();
      }
      size_t healthy = ndev;
      for (size_t h = 0; h < ndev && healthy == ndev; ++h)
        if (!errors[h]) healthy = h;
      if (healthy == ndev) throw std::runtime_error("every OpenCL device failed; last: " + why);
      log_warning("OpenCL device " + std::to_string(d) + " (" + devices_.names[d] + ") failed: " +
                  why + "; its tiles are rendered again on device " + std::to_string(healthy));
      partial[d] = FrameCounters{};
      reports[d] = DeviceReport{};
      reports[d].device = int(d);
      const auto start = Clock::now();
      render_device(ctx, faces, project_all ? &whole : nullptr, tiles, device_tiles[d],
                    states_[healthy], out, partial[d], reports[d], false);
      reports[d].render_ms = ms_since(start);
      reports[d].steps = partial[d].steps;
    }
    counters.render_ms = ms_since(t0);

    counters.gather(partial, std::move(reports), geometry.projection_ms);
    ++frames_;
  }

  template <class Real>
  void render_device(const FrameContext& ctx, const VisibleFaces& faces,
                     const EntryLists<Real>* whole, const std::vector<Tile>& tiles,
                     const std::vector<int>& list, DeviceState& s, FrameBuffers& out,
                     FrameCounters& partial, DeviceReport& report, bool fail_midway) {
    if (!whole) {  // faces-per-tile or faces-per-quadtree, once for all its tiles
      const auto p0 = Clock::now();
      device_candidates(faces, tiles, list, ctx.projection, ctx.quadtree, s.candidates);
      report.projection_ms += ms_since(p0);
    }
    for (BatchSlot& b : s.slots) b.mapped.reset();  // a failed frame's maps let go
    size_t i = 0, next_slot = 0;
    bool wrote = false;
    while (i < list.size()) {
      // Next batch: consecutive tiles of this device up to kBatchPixels.
      std::vector<int> batch;  // positions in `list`
      size_t pixels = 0;
      while (i < list.size()) {
        const Tile& t = tiles[size_t(list[i])];
        if (!batch.empty() && pixels + size_t(t.pixels()) > kBatchPixels) break;
        if (!whole && !t.empty() && s.candidates[i].empty()) {
          // No ray of this tile can enter the mesh: its pixels stay as the
          // frame's buffers were cleared (a missed ray's values), no kernel
          // work and no copy.
          ++report.tiles;
        } else if (!t.empty()) {
          batch.push_back(int(i));
          pixels += size_t(t.pixels());
        }
        ++i;
      }
      if (batch.empty()) continue;
      throw_if_cancelled(ctx.cancel);
      report.tiles += int(batch.size());
      // this batch into one slot while the other's batch, traversed, is
      // copied into the frame
      BatchSlot& b = s.slots[next_slot];
      BatchSlot& before = s.slots[1 - next_slot];
      next_slot = 1 - next_slot;
      b.batch = std::move(batch);
      guard([&] {
        run_batch(ctx, whole, tiles, list, s, b, before.mapped ? &before.ready : nullptr, report);
        if (before.mapped) scatter_batch(tiles, list, before, out, partial);
        return 0;
      });
      if (fail_midway && wrote)  // after a first batch was written into the frame
        throw cl_runtime::Error("clEnqueueNDRangeKernel (PRAY_FAULT)", CL_OUT_OF_RESOURCES);
      wrote = true;
    }
    guard([&] {
      for (BatchSlot& b : s.slots)
        if (b.mapped) scatter_batch(tiles, list, b, out, partial);
      return 0;
    });
    if (fail_midway)
      throw cl_runtime::Error("clEnqueueNDRangeKernel (PRAY_FAULT)", CL_OUT_OF_RESOURCES);
  }

  // One batch of consecutive tiles of a device (b.batch): stage its tiles on
  // the host (while the device may still traverse the batch before, done
  // when `previous` is), project their entry lists on the device, enqueue the
  // traversal and the maps of its outputs (scatter_batch copies them).
  template <class Real>
  void run_batch(const FrameContext& ctx, const EntryLists<Real>* whole,
                 const std::vector<Tile>& tiles, const std::vector<int>& list, DeviceState& s,
                 BatchSlot& b, const cl::Event* previous, DeviceReport& report) {
    auto p0 = Clock::now();
    b.shape = stage_batch(tiles, list, s, b, whole != nullptr);
    report.projection_ms += ms_since(p0);
    if (previous) previous->wait();  // the projection's time, not the batch before's
    p0 = Clock::now();
    const int slots = whole ? upload_whole_lists(*whole, tiles, list, s, b)
                            : project_batch<Real>(ctx.camera.height, s, b);
    report.projection_ms += ms_since(p0);
    traverse_batch<Real>(ctx, s, b, slots);
    map_outputs(s, b);
  }

  // Host arrays of the batch and their upload: tile rectangles, each tile's
  // first batch pixel, the tile of every work-group and the candidate faces
  // of every tile.
  BatchShape stage_batch(const std::vector<Tile>& tiles, const std::vector<int>& list,
                         DeviceState& s, BatchSlot& b, bool whole) {
    const std::vector<int>& batch = b.batch;
    const cl::Context& cx = devices_.context;
    b.rects.clear();
    b.bases.assign(1, 0);
    b.group_tiles.clear();
    b.cand_f.clear();
    b.cand_t.clear();
    b.cand_firsts.clear();
    // Batch pixel p of tile k is bases[k] + its index in the tile; each tile
    // starts on a work-group (its pixels padded to kLocal), so a work-group
    // finds its tile in group_tiles[] instead of each pixel searching bases[].
    for (size_t k = 0; k < batch.size(); ++k) {
      const Tile& t = tiles[size_t(list[size_t(batch[k])])];
      const size_t padded = round_up(size_t(t.pixels()), kLocal);
      b.rects.push_back({{t.x0, t.y0, t.x1, t.y1}});
      b.bases.push_back(b.bases.back() + cl_int(padded));
      b.group_tiles.insert(b.group_tiles.end(), padded / kLocal, cl_int(k));
      if (!whole) {
        b.cand_firsts.push_back(cl_int(b.cand_f.size()));
        for (const int32_t f : s.candidates[size_t(batch[k])]) {
          b.cand_f.push_back(f);
          b.cand_t.push_back(cl_int(k));
        }
      }
    }
    cl::CommandQueue& q = s.queue;
    BatchShape shape;
    shape.pixels = size_t(b.bases.back());
    shape.groups = b.group_tiles.size();
    b.tile_rect.ensure(cx, b.rects.size() * sizeof(cl_int4));
    b.tile_base.ensure(cx, b.bases.size() * sizeof(cl_int));
    b.group_tile.ensure(cx, shape.groups * sizeof(cl_int));
    q.enqueueWriteBuffer(b.group_tile.buffer, CL_FALSE, 0, shape.groups * sizeof(cl_int),
                         b.group_tiles.data());
    q.enqueueWriteBuffer(b.tile_rect.buffer, CL_FALSE, 0, b.rects.size() * sizeof(cl_int4),
                         b.rects.data());
    q.enqueueWriteBuffer(b.tile_base.buffer, CL_FALSE, 0, b.bases.size() * sizeof(cl_int),
                         b.bases.data());
    b.offsets.ensure(cx, (shape.pixels + 1) * sizeof(cl_int));
    return shape;
  }

  // Traditional scheme: this batch's slice of the whole-screen lists, as
  // per-pixel lists.  Returns 0 (no fixed slots).
  template <class Real>
  int upload_whole_lists(const EntryLists<Real>& whole, const std::vector<Tile>& tiles,
                         const std::vector<int>& list, DeviceState& s, BatchSlot& b) {
    const std::vector<int>& batch = b.batch;
    const BatchShape& shape = b.shape;
    const cl::Context& cx = devices_.context;
    cl::CommandQueue& q = s.queue;
    std::vector<cl_int> offsets(shape.pixels + 1, 0);
    std::vector<cl_int> ef;
    std::vector<Real> ed;
    const int sw = whole.region.x1 - whole.region.x0;
    for (size_t k = 0; k < batch.size(); ++k) {
      const Tile& t = tiles[size_t(list[size_t(batch[k])])];
      size_t p = size_t(b.bases[k]);
      for (int row = t.y0; row < t.y1; ++row)
        for (int col = t.x0; col < t.x1; ++col, ++p) {
          const size_t at = size_t(row) * size_t(sw) + size_t(col);
          for (int64_t e = whole.offset[at]; e < whole.offset[at + 1]; ++e) {
            ef.push_back(whole.face[size_t(e)]);
            ed.push_back(whole.depth[size_t(e)]);
          }
          offsets[p + 1] = cl_int(ef.size());
        }
      for (; p < size_t(b.bases[k + 1]); ++p) offsets[p + 1] = cl_int(ef.size());  // padding
    }
    b.entry_face.ensure(cx, ef.size() * sizeof(cl_int));
    b.entry_depth.ensure(cx, ed.size() * sizeof(Real));
    q.enqueueWriteBuffer(b.offsets.buffer, CL_FALSE, 0, offsets.size() * sizeof(cl_int),
                         offsets.data());
    if (!ef.empty()) {
      q.enqueueWriteBuffer(b.entry_face.buffer, CL_FALSE, 0, ef.size() * sizeof(cl_int), ef.data());
      q.enqueueWriteBuffer(b.entry_depth.buffer, CL_FALSE, 0, ed.size() * sizeof(Real), ed.data());
    }
    q.finish();
    return 0;
  }

  // Faces-per-tile or faces-per-quadtree on the device: one pass into fixed
  // slots; the per-pixel lists (count -> scan -> fill) only when a pixel
  // overflowed them.  Returns the slots per pixel, or 0 for per-pixel lists.
  template <class Real>
  int project_batch(int height, DeviceState& s, BatchSlot& b) {
    const BatchShape& shape = b.shape;
    const cl::Context& cx = devices_.context;
    cl::CommandQueue& q = s.queue;
    const size_t npix = shape.pixels;
    const cl_int n = cl_int(npix);
    const cl_int ncand = cl_int(b.cand_f.size());
    b.cand_face.ensure(cx, b.cand_f.size() * sizeof(cl_int));
    b.cand_tile.ensure(cx, b.cand_t.size() * sizeof(cl_int));
    const cl_int ntiles = cl_int(b.cand_firsts.size());
    b.cand_firsts.push_back(ncand);  // the end of the last tile's candidates
    b.cand_first.ensure(cx, b.cand_firsts.size() * sizeof(cl_int));
    if (ncand > 0) {
      q.enqueueWriteBuffer(b.cand_face.buffer, CL_FALSE, 0, b.cand_f.size() * sizeof(cl_int),
                           b.cand_f.data());
      q.enqueueWriteBuffer(b.cand_tile.buffer, CL_FALSE, 0, b.cand_t.size() * sizeof(cl_int),
                           b.cand_t.data());
      q.enqueueWriteBuffer(b.cand_first.buffer, CL_FALSE, 0, b.cand_firsts.size() * sizeof(cl_int),
                           b.cand_firsts.data());
    }
    b.counts.ensure(cx, npix * sizeof(cl_int));
    q.enqueueFillBuffer(b.counts.buffer, cl_int(0), 0, npix * sizeof(cl_int));
    // kernels/project.cl: the arguments every projection kernel shares, then its own
    auto set_projection_args = [&](cl::Kernel& k, const auto&... own) {
      set_args(k, tets_, sv_.buffer, face_code_.buffer, face_box_.buffer, b.cand_face.buffer,
               b.cand_tile.buffer, ncand, b.tile_rect.buffer, b.tile_base.buffer, cl_int(height),
               own...);
    };
    const cl::NDRange candidates_range(round_up(size_t(ncand), kLocal));
    cl_int overflow = 0;
    b.entry_face.ensure(cx, npix * kEntrySlots * sizeof(cl_int));
    b.entry_depth.ensure(cx, npix * kEntrySlots * sizeof(Real));
    if (ncand > 0) {
      b.overflow.ensure(cx, sizeof(cl_int));
      q.enqueueFillBuffer(b.overflow.buffer, cl_int(0), 0, sizeof(cl_int));
      if (s.cpu) {  // a work-item a tile
        set_projection_args(s.fill_slots_tiles, cl_int(kEntrySlots), b.counts.buffer,
                            b.entry_face.buffer, b.entry_depth.buffer, b.overflow.buffer,
                            b.cand_first.buffer, ntiles);
        q.enqueueNDRangeKernel(s.fill_slots_tiles, cl::NullRange, cl::NDRange(size_t(ntiles)),
                               cl::NDRange(1));
      } else {  // a work-item a candidate
        set_projection_args(s.fill_slots, cl_int(kEntrySlots), b.counts.buffer, b.entry_face.buffer,
                            b.entry_depth.buffer, b.overflow.buffer);
        q.enqueueNDRangeKernel(s.fill_slots, cl::NullRange, candidates_range, cl::NDRange(kLocal));
      }
      q.enqueueReadBuffer(b.overflow.buffer, CL_TRUE, 0, sizeof(cl_int), &overflow);
    }
    if (!overflow) {
      q.finish();
      return kEntrySlots;
    }
    q.enqueueFillBuffer(b.counts.buffer, cl_int(0), 0, npix * sizeof(cl_int));
    b.cursor.ensure(cx, npix * sizeof(cl_int));
    const size_t nchunks = (npix + kScanChunk - 1) / kScanChunk;
    b.chunk_sum.ensure(cx, nchunks * sizeof(cl_int));
    b.total.ensure(cx, sizeof(cl_int));
    set_projection_args(s.count, b.counts.buffer);
    q.enqueueNDRangeKernel(s.count, cl::NullRange, candidates_range, cl::NDRange(kLocal));
    set_args(s.scan_chunks, b.counts.buffer, n, cl_int(kScanChunk), b.chunk_sum.buffer);
    q.enqueueNDRangeKernel(s.scan_chunks, cl::NullRange, cl::NDRange(round_up(nchunks, kLocal)),
                           cl::NDRange(kLocal));
    set_args(s.scan_sums, b.chunk_sum.buffer, cl_int(nchunks), b.total.buffer);
    q.enqueueNDRangeKernel(s.scan_sums, cl::NullRange, cl::NDRange(1), cl::NDRange(1));
    set_args(s.scan_write, b.counts.buffer, n, cl_int(kScanChunk), b.chunk_sum.buffer,
             b.offsets.buffer, b.cursor.buffer, b.total.buffer);
    q.enqueueNDRangeKernel(s.scan_write, cl::NullRange, cl::NDRange(round_up(nchunks, kLocal)),
                           cl::NDRange(kLocal));
    cl_int total = 0;
    q.enqueueReadBuffer(b.total.buffer, CL_TRUE, 0, sizeof(cl_int), &total);
    b.entry_face.ensure(cx, size_t(total) * sizeof(cl_int));
    b.entry_depth.ensure(cx, size_t(total) * sizeof(Real));
    if (total > 0) {
      set_projection_args(s.fill, b.cursor.buffer, b.entry_face.buffer, b.entry_depth.buffer);
      q.enqueueNDRangeKernel(s.fill, cl::NullRange, candidates_range, cl::NDRange(kLocal));
    }
    q.finish();
    return 0;
  }

  // Enqueues the traversal of the batch's pixels: several rays per
  // work-item in vector lanes where that kernel covers the frame's options
  // (kernels/traverse.cl, pray_traverse_lanes), else one.
  template <class Real>
  void traverse_batch(const FrameContext& ctx, DeviceState& s, BatchSlot& b, int slots) {
    const BatchShape& shape = b.shape;
    const cl::Context& cx = devices_.context;
    const size_t npix = shape.pixels;
    b.outputs.ensure(cx, PRAY_OUT_WORDS * npix * sizeof(cl_uint));
    // per work-group: cheap and exact pieces, the largest pixel error bound's
    // float bits (kernels/traverse.cl, PRAY_GROUP_COUNTS)
    b.piece_counts.ensure(cx, kGroupCounts * shape.groups * sizeof(cl_uint));
    s.queue.enqueueFillBuffer(b.piece_counts.buffer, cl_uint(0), 0,
                              kGroupCounts * shape.groups * sizeof(cl_uint));
    const bool lanes = vector_lanes_ && precision_ == Precision::Float &&
                       ctx.mesh->tet_scalar.empty() && ctx.traversal == PRAY_TRAVERSAL_WATERTIGHT &&
                       (ctx.integrator.kind == PRAY_INTEGRATOR_AUTO ||
                        ctx.integrator.kind == PRAY_INTEGRATOR_CONSTANT);
    cl::Kernel& k = lanes ? s.traverse_lanes : s.traverse;
    typename KernelMath<Real>::Params params = traverse_params<Real>(ctx);
    params.n_pixels = cl_int(npix);
    params.capacity = slots;
    // PRAY_TRAVERSE_ARGS (kernels/traverse.cl)
    const cl::Buffer& offsets = slots > 0 ? b.counts.buffer : b.offsets.buffer;
    if (ctx.mesh->tet_scalar.empty())  // point data: a null cell_s
      set_args(k, tets_, sv_.buffer, tf_.buffer, table_.buffer, NullBuffer{}, b.tile_rect.buffer,
               b.tile_base.buffer, b.group_tile.buffer, offsets, b.entry_face.buffer,
               b.entry_depth.buffer, b.outputs.buffer, b.piece_counts.buffer, params);
    else
      set_args(k, tets_, sv_.buffer, tf_.buffer, table_.buffer, tet_scalar_, b.tile_rect.buffer,
               b.tile_base.buffer, b.group_tile.buffer, offsets, b.entry_face.buffer,
               b.entry_depth.buffer, b.outputs.buffer, b.piece_counts.buffer, params);
    if (lanes)
      s.queue.enqueueNDRangeKernel(
          k, cl::NullRange, cl::NDRange((shape.groups + kLaneItemGroups - 1) / kLaneItemGroups),
          cl::NDRange(1));
    else
      s.queue.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(npix), cl::NDRange(kLocal));
  }

  // Maps a traversed batch's outputs for reading (on a CPU device the map
  // is the buffer's own memory), done when the traversal is.
  void map_outputs(DeviceState& s, BatchSlot& b) {
    const size_t npix = b.shape.pixels;
    b.mapped = std::make_unique<MappedOutputs>(s.queue);
    b.words = b.mapped->map<cl_uint>(b.outputs.buffer, PRAY_OUT_WORDS * npix);
    b.group_counts =
        b.mapped->map<cl_uint>(b.piece_counts.buffer, kGroupCounts * b.shape.groups, &b.ready);
  }

  // Waits for a batch's maps and copies it into the frame (tiles are
  // disjoint: no locking), counting rays on the way into a local (partial's
  // fields, behind a reference, could alias the byte-sized status: every
  // increment stored); then lets go of the maps.
  void scatter_batch(const std::vector<Tile>& tiles, const std::vector<int>& list, BatchSlot& b,
                     FrameBuffers& out, FrameCounters& partial) {
    const size_t npix = b.shape.pixels;
    const size_t width = size_t(out.image.width);
    b.ready.wait();
    // the output sections (kernels/shared/types.h, PRAY_OUT_*)
    const auto section = [&](int at) { return b.words + size_t(at) * npix; };
    const float* rgba = reinterpret_cast<const float*>(section(PRAY_OUT_RGBA));
    const cl_uint* steps = section(PRAY_OUT_STEPS);
    const float* path = reinterpret_cast<const float*>(section(PRAY_OUT_PATH));
    const cl_int* entry = reinterpret_cast<const cl_int*>(section(PRAY_OUT_ENTRY));
    const cl_int* last_entry = reinterpret_cast<const cl_int*>(section(PRAY_OUT_LAST_ENTRY));
    const float* path_before_last =
        reinterpret_cast<const float*>(section(PRAY_OUT_PATH_BEFORE_LAST));
    const cl_uchar* status = reinterpret_cast<const cl_uchar*>(section(PRAY_OUT_STATUS));
    FrameCounters seen;
    for (size_t g = 0; g < b.shape.groups; ++g) {
      const cl_uint* c = b.group_counts + kGroupCounts * g;
      seen.cheap_pieces += c[0];
      seen.exact_pieces += c[1];
      float err = 0;
      std::memcpy(&err, &c[2], sizeof err);
      seen.error_bound = std::max(seen.error_bound, double(err));
    }
    for (size_t k = 0; k < b.batch.size(); ++k) {
      const Tile& t = tiles[size_t(list[size_t(b.batch[k])])];
      size_t p = size_t(b.bases[k]);
      for (int row = t.y0; row < t.y1; ++row) {
        const size_t pix = size_t(row) * width + size_t(t.x0);
        const size_t w = size_t(t.x1 - t.x0);
        std::copy_n(rgba + 4 * p, 4 * w, &out.image.rgba[4 * pix]);
        std::copy_n(steps + p, w, &out.steps[pix]);
        std::copy_n(path + p, w, &out.path[pix]);
        std::copy_n(status + p, w, &out.status[pix]);
        std::copy_n(entry + p, w, &out.entry[pix]);
        std::copy_n(last_entry + p, w, &out.last_entry[pix]);
        std::copy_n(path_before_last + p, w, &out.path_before_last[pix]);
        for (size_t c = 0; c < w; ++c) seen.add_status(status[p + c], steps[p + c]);
        p += w;
      }
    }
    partial.add(seen);
    b.mapped->unmap();
    b.mapped.reset();
  }

  Precision precision_;
  bool vector_lanes_;
  cl_runtime::Devices devices_;
  cl::Program project_, traverse_;
  std::vector<DeviceState> states_;
  uint64_t mesh_id_ = 0;
  cl::Buffer tets_;
  cl::Buffer tet_scalar_;  // cell data only
  GrowBuffer sv_, face_code_, face_box_, tf_, table_;
  std::vector<float> screen_f_;
  std::vector<double> screen_d_;
  int frames_ = 0;  // frames rendered (PRAY_FAULT's frame number)
};

}  // namespace

std::unique_ptr<Backend> make_opencl_backend(const OpenClOptions& options) {
  return std::make_unique<OpenClBackend>(options);
}

std::string opencl_platform_version() {
  cl_runtime::ensure_kernel_cache_dir();
  std::vector<cl::Platform> platforms;
  try {
    cl::Platform::get(&platforms);
    if (!platforms.empty())
      return platforms[0].getInfo<CL_PLATFORM_NAME>() + ": " +
             platforms[0].getInfo<CL_PLATFORM_VERSION>();
  } catch (const cl::Error&) {
  }
  return "no OpenCL";
}

}  // namespace pray
