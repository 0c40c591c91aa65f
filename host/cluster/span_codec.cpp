#include "cluster/span_codec.h"

#include <Imath/half.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include "io/image.h"
#include "util/wire.h"

namespace pray {
namespace {

size_t colour_bytes(PixelFormat f) {
  switch (f) {
    case PixelFormat::Float32:
      return 16;
    case PixelFormat::Half:
      return 8;
    case PixelFormat::Rgb8:
      return 3;
  }
  return 16;
}

// A pixel as the master's frame starts (so not sent).
bool empty_pixel(const FrameBuffers& frame, size_t pix, const SpanCodecOptions& o) {
  const float* c = &frame.image.rgba[4 * pix];
  return c[0] == 0 && c[1] == 0 && c[2] == 0 && c[3] == 0 && frame.steps[pix] == 0 &&
         frame.path[pix] == 0 && frame.status[pix] == 0 && (!o.warp || frame.entry[pix] == -1);
}

void put_pixel(const FrameBuffers& frame, size_t pix, const SpanCodecOptions& o, wire::Writer& w) {
  const float* c = &frame.image.rgba[4 * pix];
  switch (o.format) {
    case PixelFormat::Float32:
      for (int k = 0; k < 4; ++k) w.f32(c[k]);
      break;
    case PixelFormat::Half:
      for (int k = 0; k < 4; ++k) w.u16(Imath::half(c[k]).bits());
      break;
    case PixelFormat::Rgb8: {
      uint8_t rgb[3];
      composite_rgb8(c, o.background, rgb);
      for (const uint8_t v : rgb) w.u8(v);
      break;
    }
  }
  if (o.path_cost || o.warp) w.f32(frame.path[pix]);
  if (!o.path_cost || o.warp) w.u32(frame.steps[pix]);
  w.u8(frame.status[pix]);
  if (o.warp) {
    w.i32(frame.entry[pix]);
    w.i32(frame.last_entry[pix]);
    w.f32(frame.path_before_last[pix]);
  }
}

void get_pixel(wire::Reader& r, const SpanCodecOptions& o, FrameBuffers& frame, size_t pix) {
  float* c = &frame.image.rgba[4 * pix];
  switch (o.format) {
    case PixelFormat::Float32:
      for (int k = 0; k < 4; ++k) c[k] = r.f32();
      break;
    case PixelFormat::Half:
      for (int k = 0; k < 4; ++k) {
        Imath::half h;
        h.setBits(r.u16());
        c[k] = float(h);
      }
      break;
    case PixelFormat::Rgb8:
      // Already composited over the background: opaque (see composite_rgb8).
      for (int k = 0; k < 3; ++k) c[k] = float(r.u8()) / 255.0f;
      c[3] = 1.0f;
      break;
  }
  if (o.path_cost || o.warp) frame.path[pix] = r.f32();
  if (!o.path_cost || o.warp) frame.steps[pix] = r.u32();
  frame.status[pix] = r.u8();
  if (o.warp) {  // faces checked against the mesh where they are used
    frame.entry[pix] = r.i32();
    frame.last_entry[pix] = r.i32();
    frame.path_before_last[pix] = r.f32();
  }
}

}  // namespace

size_t pixel_record_bytes(const SpanCodecOptions& o) {
  return colour_bytes(o.format) + 4 + 1 + (o.warp ? 16 : 0);
}

size_t encode_spans(const FrameBuffers& frame, const std::vector<Tile>& tiles,
                    const SpanCodecOptions& options, std::vector<uint8_t>& out) {
  wire::Writer w(out);
  const size_t count_at = out.size();
  w.u32(0);  // span count, patched below
  uint32_t spans = 0;
  const size_t width = size_t(frame.image.width);
  for (const Tile& t : tiles) {
    for (int y = t.y0; y < t.y1; ++y) {
      const size_t row = size_t(y) * width;
      int x = t.x0;
      while (x < t.x1) {
        while (x < t.x1 && empty_pixel(frame, row + size_t(x), options)) ++x;
        if (x == t.x1) break;
        const int start = x;
        while (x < t.x1 && !empty_pixel(frame, row + size_t(x), options)) ++x;
        w.u32(uint32_t(row + size_t(start)));  // offset into the raster
        w.u32(uint32_t(x - start));            // pixels that follow
        for (int k = start; k < x; ++k) put_pixel(frame, row + size_t(k), options, w);
        ++spans;
      }
    }
  }
  for (int k = 0; k < 4; ++k) out[count_at + size_t(k)] = uint8_t(spans >> (8 * k));
  return spans;
}

size_t decode_spans(const uint8_t* data, size_t size, const SpanCodecOptions& options,
                    FrameBuffers& frame, const std::vector<int32_t>* owner, int32_t sender) {
  wire::Reader r(data, size, "sub-image");
  const size_t record = pixel_record_bytes(options);
  const uint32_t spans = r.count(8);
  const uint64_t pixels = uint64_t(frame.image.width) * uint64_t(frame.image.height);
  size_t written = 0;
  for (uint32_t s = 0; s < spans; ++s) {
    const uint32_t offset = r.u32(), count = r.u32();
    if (count == 0 || uint64_t(offset) + count > pixels)
      r.fail("span " + std::to_string(s) + " outside the image");
    if (r.left() / record < count) r.fail("span " + std::to_string(s) + " pixels past the end");
    if (owner && owner->size() != pixels) r.fail("owner map of another size");
    if (owner && !std::all_of(owner->begin() + offset, owner->begin() + offset + count,
                              [&](int32_t o) { return o == sender; }))
      r.fail("span " + std::to_string(s) + " outside the sender's tiles");
    for (uint32_t k = 0; k < count; ++k) get_pixel(r, options, frame, size_t(offset) + k);
    written += count;
  }
  if (r.left() != 0) r.fail(std::to_string(r.left()) + " trailing bytes");
  return written;
}

}  // namespace pray
