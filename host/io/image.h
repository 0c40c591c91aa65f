// host/io/image.h — RGBA float images and the files they live in.
// Owns: the in-memory image, EXR/PNG/PPM writing and reading, the image
// comparison of `pray compare`.  Must not know about meshes or rendering.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace pray {

// Linear, premultiplied RGBA, row 0 at the top, 4 floats per pixel.
struct Image {
  int width = 0, height = 0;
  std::vector<float> rgba;

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgba(size_t(w) * size_t(h) * 4, 0.0f) {}
  float* pixel(int x, int y) { return &rgba[(size_t(y) * size_t(width) + size_t(x)) * 4]; }
  const float* pixel(int x, int y) const {
    return &rgba[(size_t(y) * size_t(width) + size_t(x)) * 4];
  }
};

struct WriteOptions {
  std::array<float, 3> background{0, 0, 0};  // composited under 8-bit outputs only
  bool half = false;                         // EXR: 16-bit half channels
};

// The 8-bit value PNG/PPM store for a premultiplied pixel: C + (1 - A) bg,
// clamped to [0, 1], rounded (half away from zero) — 3 bytes.
void composite_rgb8(const float* rgba, const std::array<float, 3>& background, uint8_t* out);

// Writes by extension (.exr, .png, .ppm), through a temporary file renamed
// into place, so that a killed run never leaves a truncated image under the
// final name.  Throws std::runtime_error with one line on failure.
void write_image(const std::string& path, const Image& image, const WriteOptions& options = {});

// Throws std::runtime_error "unknown extension ".jpg" (supported: .exr, .png, .ppm)" unless
// write_image can write `path` (checked before the first frame, not after it).
void check_image_path(const std::string& path);

// Reads .exr (RGBA or RGB float/half), .png (8/16-bit, grey/RGB/RGBA) or .ppm
// (P6, maxval <= 65535); 8/16-bit values are scaled to [0, 1].  Throws
// std::runtime_error with one line naming the file and the problem.
Image read_image(const std::string& path);

// `pray compare`: RGBA, linear float.
struct ImageDiff {
  double rmse = 0;  // over all channels of all pixels
  double max_abs = 0;
  double psnr = 0;                 // 20 log10(1 / rmse); +inf when identical
  long long pixels_differing = 0;  // pixels with any channel differing
};
ImageDiff compare_images(const Image& a, const Image& b);  // throws if sizes differ

// `%04d`-style frame numbering: "out/f%04d.png", 7 -> "out/f0007.png".  A
// name without a printf conversion gets "_0007" before the extension when
// numbered is true.
std::string frame_path(const std::string& pattern, int frame, bool numbered);

}  // namespace pray
