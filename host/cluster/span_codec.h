// host/cluster/span_codec.h — encoded sub-images (section 4.4, Figure 4.10).
// Owns: the byte layout of a rank's sub-image: spans of contiguous non-empty
// pixels, each (offset, count, count colours) in the output's precision
// (float32, half, or the 8-bit composited value an 8-bit file will hold),
// and the rank's cells of the next frame's estimate (plan/cell_frame.h:
// runs of cells with rays, their sums as variable-length integers), both
// decoded losslessly into the master's frame.  What the picture needs and
// what the planner reads, no per-pixel costs.  Pure bytes: no MPI here (the
// decoders are fuzzed).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "plan/cell_frame.h"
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
  bool path_cost = false;                    // cells' cost: path length instead of steps
  bool warp = false;  // cells carry what the master's warped estimate needs (CellFrame)
};

// Bytes of one pixel's colour in this format.
size_t pixel_record_bytes(const SpanCodecOptions& options);

// Appends the encoded pixels of `tiles` of `frame` to out.  A pixel is empty
// (not sent) when its colour is all zero; the master's frame starts zeroed,
// so decoding is lossless.  Returns the span count.
size_t encode_spans(const FrameBuffers& frame, const std::vector<Tile>& tiles,
                    const SpanCodecOptions& options, std::vector<uint8_t>& out);

// Which rank renders each pixel of a frame, as each image row's runs of
// columns: a sub-image may write its sender's pixels only.  Made from the
// plan's tiles, in time and memory of the tiles' rows, not of the pixels.
class PixelOwners {
 public:
  PixelOwners() = default;
  // tiles[t] is rendered by rank_of_tile[t]; a pixel no tile covers is no
  // rank's.  Tiles of one rank side by side in a row make one run.
  PixelOwners(int width, int height, const std::vector<Tile>& tiles,
              const std::vector<int32_t>& rank_of_tile);
  int width() const { return width_; }
  int height() const { return height_; }
  // Whether the `count` pixels from `offset` (row by row) are all `rank`'s.
  bool owns(int32_t rank, uint64_t offset, uint64_t count) const;

 private:
  struct Run {
    int32_t x0, x1, rank;
  };
  int width_ = 0, height_ = 0;
  std::vector<Run> runs_;          // row by row, each row's by x0
  std::vector<size_t> row_start_;  // row y's runs: [row_start_[y], row_start_[y + 1])
};

// Decodes spans from [data, data + size) into frame (same size as encoded).
// Throws std::runtime_error on anything malformed (never reads or writes out
// of bounds: a span ending past the frame is refused), having written no
// pixel.  With `owners`, every pixel written must be `sender`'s: a sub-image
// writes only its rank's tiles (the master's own render writes the others
// meanwhile); the colours are then decoded on the usable CPUs.  Returns the
// number of pixels written.
size_t decode_spans(const uint8_t* data, size_t size, const SpanCodecOptions& options,
                    FrameBuffers& frame, const PixelOwners* owners = nullptr, int32_t sender = 0);

// Appends the cells of `cells` that hold rays: runs of consecutive cells,
// each cell a bitmask of its ray kinds and each kind's sums (rays, cost;
// with the warp inputs its positions, depths and paths).  Returns the runs.
size_t encode_cells(const CellFrame& cells, std::vector<uint8_t>& out);

// Adds the encoded cells to `cells` (reset for the frame: the grid and warp
// inputs the encoder had).  Throws std::runtime_error on anything malformed:
// a run past the grid, a kind with no rays, offsets past the cell's side,
// sums that overflow, trailing bytes.  Returns the cells read.
size_t decode_cells(const uint8_t* data, size_t size, CellFrame& cells);

}  // namespace pray
