#include "render/render_memory.h"

#include <algorithm>
#include <cmath>

#include "render/opencl/batch.h"

namespace pray {
namespace {

// FrameBuffers (render/frame.h): RGBA floats, steps, path, status, entry face,
// last entry face and the path before it.
constexpr double kFrameBuffersPerPixel = 16 + 4 + 4 + 1 + 4 + 4 + 4;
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
// Per batch pixel: device counts, cursor, offsets, RGBA, steps, path, status,
// entry, last entry, path before it ...
constexpr double kClDevicePerPixel = 4 + 4 + 4 + 16 + 4 + 4 + 1 + 4 + 4 + 4;
// ... and the host staging copies of the outputs.
constexpr double kClHostPerPixel = 16 + 4 + 4 + 1 + 4 + 4 + 4;

}  // namespace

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
  e.frame = saturating_bytes(px, kFrameBuffersPerPixel + kCostMapsPerPixel + kEncodePerPixel);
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
  e.mesh = saturating_bytes(mesh, 1);
  e.devices = saturating_add(saturating_bytes(per_device, devices),
                             s.project_all ? saturating_bytes(entry_lists(px), 1) : 0);
  return e;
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
