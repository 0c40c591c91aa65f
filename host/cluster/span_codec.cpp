#include "cluster/span_codec.h"

#include <Imath/half.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "io/image.h"
#include "util/parallel.h"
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
bool empty_pixel(const FrameBuffers& frame, size_t pix) {
  const float* c = &frame.image.rgba[4 * pix];
  return c[0] == 0 && c[1] == 0 && c[2] == 0 && c[3] == 0;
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
}

// float(v) / 255 for every 8-bit value: what an 8-bit pixel decodes to.
const std::array<float, 256>& unit_bytes() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int v = 0; v < 256; ++v) t[size_t(v)] = float(v) / 255.0f;
    return t;
  }();
  return table;
}

// The colours of `count` pixels, encoded at `src` (bounds checked by the
// caller), into `dst` (4 floats a pixel).
void get_pixels(const uint8_t* src, size_t count, PixelFormat format, float* dst) {
  static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the wire is little-endian");
  switch (format) {
    case PixelFormat::Float32:
      std::memcpy(dst, src, count * 16);
      break;
    case PixelFormat::Half:
      for (size_t k = 0; k < 4 * count; ++k) {
        Imath::half h;
        h.setBits(uint16_t(src[2 * k] | src[2 * k + 1] << 8));
        dst[k] = float(h);
      }
      break;
    case PixelFormat::Rgb8: {
      // Already composited over the background: opaque (see composite_rgb8).
      const std::array<float, 256>& unit = unit_bytes();
      for (size_t k = 0; k < count; ++k, src += 3, dst += 4) {
        dst[0] = unit[src[0]];
        dst[1] = unit[src[1]];
        dst[2] = unit[src[2]];
        dst[3] = 1.0f;
      }
      break;
    }
  }
}

// Unsigned LEB128: 7 bits a byte, low first; at most 10 bytes.
void put_varint(std::vector<uint8_t>& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(uint8_t(v) | 0x80);
    v >>= 7;
  }
  out.push_back(uint8_t(v));
}
uint64_t get_varint(wire::Reader& r) {
  uint64_t v = 0;
  for (int shift = 0; shift < 64; shift += 7) {
    const uint8_t b = r.u8();
    if (shift == 63 && b > 1) r.fail("varint past 64 bits");
    v |= uint64_t(b & 0x7f) << shift;
    if (!(b & 0x80)) return v;
  }
  r.fail("varint past 64 bits");
}
// Signed values zigzag-coded (small magnitudes stay short).
void put_signed(std::vector<uint8_t>& out, int64_t v) {
  put_varint(out, (uint64_t(v) << 1) ^ uint64_t(v >> 63));
}
int64_t get_signed(wire::Reader& r) {
  const uint64_t u = get_varint(r);
  return int64_t(u >> 1) ^ -int64_t(u & 1);
}

bool has_rays(const CellRays& c) {
  return c[0].rays || c[1].rays || c[2].rays;
}

// a + b, refusing a sum that wraps
template <class T>
T checked_sum(wire::Reader& r, T a, T b) {
  T s;
  if (__builtin_add_overflow(a, b, &s)) r.fail("a cell's sum overflows");
  return s;
}

}  // namespace

size_t pixel_record_bytes(const SpanCodecOptions& o) {
  return colour_bytes(o.format);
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
        while (x < t.x1 && empty_pixel(frame, row + size_t(x))) ++x;
        if (x == t.x1) break;
        const int start = x;
        while (x < t.x1 && !empty_pixel(frame, row + size_t(x))) ++x;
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

PixelOwners::PixelOwners(int width, int height, const std::vector<Tile>& tiles,
                         const std::vector<int32_t>& rank_of_tile)
    : width_(width), height_(height), row_start_(size_t(std::max(height, 0)) + 1, 0) {
  // counted per row, then placed, then each row's runs sorted and joined
  auto rows_of = [&](const Tile& t) {
    return std::pair{std::clamp(t.y0, 0, height), std::clamp(t.y1, 0, height)};
  };
  for (const Tile& t : tiles) {
    const auto [y0, y1] = rows_of(t);
    if (std::clamp(t.x0, 0, width) < std::clamp(t.x1, 0, width))
      for (int y = y0; y < y1; ++y) ++row_start_[size_t(y) + 1];
  }
  for (size_t y = 0; y < size_t(height_); ++y) row_start_[y + 1] += row_start_[y];
  runs_.resize(row_start_.back());
  std::vector<size_t> next(row_start_.begin(), row_start_.end() - 1);
  for (size_t t = 0; t < tiles.size(); ++t) {
    const Tile& tile = tiles[t];
    const auto [y0, y1] = rows_of(tile);
    const int x0 = std::clamp(tile.x0, 0, width), x1 = std::clamp(tile.x1, 0, width);
    if (x0 >= x1) continue;
    for (int y = y0; y < y1; ++y) runs_[next[size_t(y)]++] = {x0, x1, rank_of_tile[t]};
  }
  size_t out = 0;
  for (size_t y = 0; y < size_t(height_); ++y) {
    const size_t begin = row_start_[y], end = row_start_[y + 1];
    std::sort(runs_.begin() + ptrdiff_t(begin), runs_.begin() + ptrdiff_t(end),
              [](const Run& a, const Run& b) { return a.x0 < b.x0; });
    row_start_[y] = out;
    for (size_t i = begin; i < end; ++i) {
      if (out > row_start_[y] && runs_[out - 1].rank == runs_[i].rank &&
          runs_[out - 1].x1 == runs_[i].x0)
        runs_[out - 1].x1 = runs_[i].x1;
      else
        runs_[out++] = runs_[i];
    }
  }
  row_start_[size_t(height_)] = out;
  runs_.resize(out);
}

bool PixelOwners::owns(int32_t rank, uint64_t offset, uint64_t count) const {
  const uint64_t w = uint64_t(width_);
  if (w == 0 || offset + count > w * uint64_t(height_)) return false;
  while (count > 0) {  // a row's part at a time
    const size_t y = size_t(offset / w);
    const int32_t x = int32_t(offset % w);
    const uint64_t here = std::min<uint64_t>(count, w - uint64_t(x));
    const auto begin = runs_.begin() + ptrdiff_t(row_start_[y]);
    const auto end = runs_.begin() + ptrdiff_t(row_start_[y + 1]);
    // the last run starting at or before x
    auto it = std::upper_bound(begin, end, x, [](int32_t v, const Run& r) { return v < r.x0; });
    if (it == begin) return false;
    --it;
    if (it->rank != rank || uint64_t(x) + here > uint64_t(it->x1)) return false;
    offset += here;
    count -= here;
  }
  return true;
}

size_t decode_spans(const uint8_t* data, size_t size, const SpanCodecOptions& options,
                    FrameBuffers& frame, const PixelOwners* owners, int32_t sender) {
  wire::Reader r(data, size, "sub-image");
  const size_t record = pixel_record_bytes(options);
  const uint32_t count = r.count(8);
  const uint64_t pixels = uint64_t(frame.image.width) * uint64_t(frame.image.height);
  if (frame.image.rgba.size() != 4 * pixels) r.fail("a frame of another size");
  if (owners && (owners->width() != frame.image.width || owners->height() != frame.image.height))
    r.fail("owners of a frame of another size");
  // Every span's place first, so that a malformed message writes nothing.
  struct Span {
    const uint8_t* colours;
    uint32_t offset, count;
  };
  std::vector<Span> spans(count);
  for (uint32_t s = 0; s < count; ++s) {
    const uint32_t offset = r.u32(), n = r.u32();
    if (n == 0 || uint64_t(offset) + n > pixels)
      r.fail("span " + std::to_string(s) + " outside the image");
    if (r.left() / record < n) r.fail("span " + std::to_string(s) + " pixels past the end");
    if (owners && !owners->owns(sender, offset, n))
      r.fail("span " + std::to_string(s) + " outside the sender's tiles");
    spans[s] = {r.take(size_t(n) * record), offset, n};
  }
  if (r.left() != 0) r.fail(std::to_string(r.left()) + " trailing bytes");
  // Then the colours, in parts of about equal pixels on the usable CPUs
  // (disjoint pixels: the spans of one sub-image within its sender's tiles
  // do not overlap; without owners the last span written wins, as serially).
  size_t written = 0;
  for (const Span& sp : spans) written += sp.count;
  constexpr size_t kPixelsAPart = size_t(1) << 16;
  const size_t parts = std::clamp<size_t>(written / kPixelsAPart, 1, size_t(usable_cpus()));
  std::vector<size_t> first(parts + 1, spans.size());
  first[0] = 0;
  for (size_t s = 0, part = 1, seen = 0; s < spans.size() && part < parts; ++s) {
    seen += spans[s].count;
    if (seen >= written * part / parts) first[part++] = s + 1;
  }
  float* rgba = frame.image.rgba.data();
  auto decode_part = [&](size_t part) {
    for (size_t s = first[part]; s < first[part + 1]; ++s)
      get_pixels(spans[s].colours, spans[s].count, options.format,
                 rgba + 4 * size_t(spans[s].offset));
  };
  if (parts == 1 || owners == nullptr)
    for (size_t part = 0; part < parts; ++part) decode_part(part);
  else
    run_on_threads(parts, decode_part);
  return written;
}

size_t encode_cells(const CellFrame& cells, std::vector<uint8_t>& out) {
  const std::vector<CellRays>& c = cells.cells();
  // the runs first: (first cell after the last run's end, count)
  std::vector<std::pair<size_t, size_t>> runs;
  for (size_t i = 0; i < c.size();) {
    if (!has_rays(c[i])) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j < c.size() && has_rays(c[j])) ++j;
    runs.push_back({i, j - i});
    i = j;
  }
  put_varint(out, runs.size());
  size_t end = 0;
  for (const auto& [first, count] : runs) {
    put_varint(out, first - end);
    put_varint(out, count);
    end = first + count;
    for (size_t i = first; i < end; ++i) {
      uint8_t mask = 0;
      for (int k = 0; k < kRayKinds; ++k) mask |= uint8_t(c[i][size_t(k)].rays ? 1 << k : 0);
      out.push_back(mask);
      for (int k = 0; k < kRayKinds; ++k) {
        const RayBundle& b = c[i][size_t(k)];
        if (!b.rays) continue;
        put_varint(out, b.rays);
        put_varint(out, b.cost);
        if (!cells.warp_inputs()) continue;
        put_varint(out, b.cols);
        put_varint(out, b.rows);
        put_signed(out, b.depth);
        put_varint(out, b.path);
        if (RayKind(k) != RayKind::TwoSpans) continue;
        put_varint(out, b.before);
        put_signed(out, b.last_depth);
      }
    }
  }
  return runs.size();
}

size_t decode_cells(const uint8_t* data, size_t size, CellFrame& cells) {
  wire::Reader r(data, size, "sub-image cells");
  std::vector<CellRays>& c = cells.cells();
  const uint64_t side = uint64_t(cells.grid().side);
  const uint64_t runs = get_varint(r);
  if (runs > size) r.fail("more runs than bytes");
  uint64_t end = 0, read = 0;
  for (uint64_t run = 0; run < runs; ++run) {
    const uint64_t gap = get_varint(r), count = get_varint(r);
    if (gap > c.size() || count == 0 || count > c.size() || end + gap + count > c.size())
      r.fail("run " + std::to_string(run) + " outside the grid");
    const uint64_t first = end + gap;
    end = first + count;
    for (uint64_t i = first; i < end; ++i) {
      const uint8_t mask = r.u8();
      if (mask == 0 || mask >= (1 << kRayKinds)) r.fail("a cell without rays or of unknown kinds");
      for (int k = 0; k < kRayKinds; ++k) {
        if (!(mask & (1 << k))) continue;
        RayBundle b;
        const uint64_t rays = get_varint(r);
        if (rays == 0 || rays > side * side) r.fail("a cell with more rays than pixels");
        b.rays = uint32_t(rays);
        b.cost = get_varint(r);
        if (cells.warp_inputs()) {
          b.cols = get_varint(r);
          b.rows = get_varint(r);
          if (b.cols > rays * (side - 1) || b.rows > rays * (side - 1))
            r.fail("a cell's rays outside it");
          b.depth = get_signed(r);
          b.path = get_varint(r);
          if (RayKind(k) == RayKind::TwoSpans) {
            b.before = get_varint(r);
            b.last_depth = get_signed(r);
          }
        }
        RayBundle& a = c[size_t(i)][size_t(k)];
        a.rays = checked_sum(r, a.rays, b.rays);
        a.cost = checked_sum(r, a.cost, b.cost);
        a.cols = checked_sum(r, a.cols, b.cols);
        a.rows = checked_sum(r, a.rows, b.rows);
        a.depth = checked_sum(r, a.depth, b.depth);
        a.path = checked_sum(r, a.path, b.path);
        a.before = checked_sum(r, a.before, b.before);
        a.last_depth = checked_sum(r, a.last_depth, b.last_depth);
      }
      ++read;
    }
  }
  if (r.left() != 0) r.fail(std::to_string(r.left()) + " trailing bytes");
  return size_t(read);
}

}  // namespace pray
