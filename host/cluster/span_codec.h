// host/cluster/span_codec.h — encoded sub-images (section 4.4, Figure 4.10).
// Owns: the byte layout of a rank's sub-image: spans of contiguous non-empty
// pixels, each (offset, count, count pixel records), and its lossless
// decoding into the master's frame.  A pixel record carries the colour in
// the output's precision (float32, half, or the 8-bit composited value an
// 8-bit file will hold), the per-pixel cost of the next frame's estimate,
// the ray status and, when the master warps its estimate, both costs, the
// faces the ray first and last entered by and the path walked before the
// last (the spans and depths it warps from: every rank walks the same mesh).  Pure bytes: no MPI
// here (the decoder is fuzzed).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "render/frame.h"
#include "tiling/tile.h"

namespace pray {

enum class PixelFormat : uint8_t {
  Float32 = 0,  // EXR float, or no image output
  Half = 1,     // EXR half
  Rgb8 = 2,     // PNG / PPM: composited over the background, opaque
};

struct SpanCodecOptions {
  PixelFormat format = PixelFormat::Float32;
  std::array<float, 3> background{0, 0, 0};  // for Rgb8
  bool path_cost = false;                    // cost: path length (float) instead of steps
  bool warp = false;  // what the master's warped estimate needs: steps, path, first and
                      // last entry face codes and the path before the last
};

// Bytes of one pixel record in this format.
size_t pixel_record_bytes(const SpanCodecOptions& options);

// Appends the encoded pixels of `tiles` of `frame` to out.  A pixel is empty
// (not sent) when its colour, cost and status are all zero; the master's
// frame starts zeroed, so decoding is lossless.  Returns the span count.
size_t encode_spans(const FrameBuffers& frame, const std::vector<Tile>& tiles,
                    const SpanCodecOptions& options, std::vector<uint8_t>& out);

// Decodes spans from [data, data + size) into frame (same size as encoded).
// Throws std::runtime_error on anything malformed (never reads out of bounds).
// With `owner` (a value per pixel), every pixel written must be `sender`'s:
// a sub-image writes only its rank's tiles (the master's own render writes
// the others meanwhile).  Returns the number of pixels written.
size_t decode_spans(const uint8_t* data, size_t size, const SpanCodecOptions& options,
                    FrameBuffers& frame, const std::vector<int32_t>* owner = nullptr,
                    int32_t sender = 0);

}  // namespace pray
