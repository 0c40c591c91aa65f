#include "optics/transfer_function.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string_view>

#include "shared/types.h"
#include "util/error.h"
#include "util/text_reader.h"

namespace pray {
namespace {

constexpr int kMaxPoints = 256;

TransferFunction preset(const std::string& name) {
  TransferFunction tf;
  tf.name = name;
  if (name == "grey") {
    tf.points = {{0.0, 0.0, 0.0, 0.0, 0.0}, {1.0, 1.0, 1.0, 1.0, 4.0}};
  } else if (name == "rainbow") {
    tf.points = {{0.00, 0.10, 0.00, 0.60, 0.0}, {0.20, 0.00, 0.40, 1.00, 0.6},
                 {0.40, 0.00, 0.90, 0.60, 1.2}, {0.60, 0.60, 1.00, 0.00, 1.8},
                 {0.80, 1.00, 0.60, 0.00, 2.6}, {1.00, 1.00, 0.05, 0.00, 4.0}};
  } else if (name == "fire") {
    tf.points = {{0.00, 0.00, 0.00, 0.00, 0.0},
                 {0.30, 0.50, 0.00, 0.00, 0.8},
                 {0.60, 1.00, 0.35, 0.00, 2.0},
                 {0.85, 1.00, 0.80, 0.10, 3.5},
                 {1.00, 1.00, 1.00, 0.85, 5.0}};
  } else if (name == "bands") {
    // Thin, nearly opaque bands on a faint background: transfer-function
    // features much narrower than a tetrahedron, the hard case for
    // integrators that sample the segment midpoint.
    tf.points = {{0.0, 0.2, 0.2, 0.3, 0.05}};
    const double centres[] = {0.25, 0.5, 0.75};
    const double colours[][3] = {{0.1, 0.4, 1.0}, {0.1, 1.0, 0.3}, {1.0, 0.3, 0.1}};
    for (int k = 0; k < 3; ++k) {
      const double c = centres[k], w = 0.012;
      const auto& col = colours[k];
      tf.points.push_back({c - w, 0.2, 0.2, 0.3, 0.05});
      tf.points.push_back({c, col[0], col[1], col[2], 60.0});
      tf.points.push_back({c + w, 0.2, 0.2, 0.3, 0.05});
    }
    tf.points.push_back({1.0, 0.2, 0.2, 0.3, 0.05});
  } else {
    tf.points.clear();
  }
  return tf;
}

// The file through the mesh loaders' reader: read in one go (a FIFO, a
// device or a directory is refused instead of read forever), whole-token
// numbers, and "<path>: line <n>: <problem>" messages.
TransferFunction read_file(const std::string& path) {
  std::string bytes;
  try {
    // 256 control points of five numbers fit in a few KiB; 1 MiB leaves
    // room for comments, and keeps a 10 GB file from being read at all.
    bytes = text::read_whole_file(path, uint64_t(1) << 20);
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) +
                     " (transfer function presets: grey, rainbow, fire, bands)");
  }
  text::TextReader in(path, bytes, /*hash_comments=*/true);
  TransferFunction tf;
  tf.name = path;
  static constexpr const char* kNames[5] = {"s", "r", "g", "b", "a"};
  std::string_view tok[6];
  size_t n = 0;
  while (in.next_record(tok, 6, n)) {
    if (n != 5) in.fail("expected 5 numbers `s r g b a`, found " + std::to_string(n) + " fields");
    double v[5];
    for (size_t k = 0; k < 5; ++k) {
      v[k] = in.real(tok[k], kNames[k]);
      if (!std::isfinite(v[k])) in.fail(std::string(kNames[k]) + " is not finite");
    }
    if (v[0] < 0 || v[0] > 1) in.fail("s must lie in [0, 1]");
    if (v[1] < 0 || v[2] < 0 || v[3] < 0 || v[1] > 1 || v[2] > 1 || v[3] > 1)
      in.fail("colour must lie in [0, 1]");
    if (v[4] < 0) in.fail("extinction must be >= 0");
    // a * --density becomes a float in the kernels' table.
    if (v[4] > 1e30) in.fail("extinction " + text::format_real(v[4]) + " is too large");
    if (!tf.points.empty() && v[0] <= tf.points.back().s)
      in.fail("s must increase strictly from line to line");
    if (tf.points.size() >= kMaxPoints)
      in.fail("more than " + std::to_string(kMaxPoints) + " control points");
    tf.points.push_back({v[0], v[1], v[2], v[3], v[4]});
  }
  if (tf.points.empty()) throw InputError(path + ": no control points");
  return tf;
}

}  // namespace

std::vector<std::string> transfer_function_presets() {
  return {"grey", "rainbow", "fire", "bands"};
}

bool is_transfer_function_preset(const std::string& name) {
  return !preset(name).points.empty();
}

TransferFunction load_transfer_function(const std::string& preset_or_path) {
  TransferFunction tf = preset(preset_or_path);
  if (!tf.points.empty()) return tf;
  return read_file(preset_or_path);
}

std::vector<float> pack_transfer_table(const std::vector<float>& points) {
  const int n = int(points.size() / 5);
  if (n < 1 || points.size() % 5 != 0)
    throw std::invalid_argument("pack_transfer_table: needs 5 floats per control point");
  // Finite ends: every entry of the table is a finite float (the fuzz target checks).
  constexpr float kBig = std::numeric_limits<float>::max();
  std::vector<float> out = points;
  out.resize(5 * size_t(n) + PRAY_TF_RECORD * size_t(n + 1), 0.0f);
  const auto point = [&](int k) { return &points[5 * size_t(k)]; };
  for (int k = -1; k < n; ++k) {
    float* rec = &out[5 * size_t(n) + PRAY_TF_RECORD * size_t(k + 1)];
    const float* from = point(k < 0 ? 0 : k);  // the ends hold their value
    rec[PRAY_TF_LO] = k < 0 ? -kBig : from[0];
    rec[PRAY_TF_HI] = k + 1 < n ? point(k + 1)[0] : kBig;
    rec[PRAY_TF_ORIGIN] = from[0];
    double colour_slope = 0;
    for (int c = 0; c < 4; ++c) {
      rec[PRAY_TF_VALUE + c] = from[1 + c];
      if (k < 0 || k + 1 >= n) continue;  // flat outside [s_0, s_{n-1}]
      const float* to = point(k + 1);
      const double width = double(to[0]) - double(from[0]);
      // Two control points may round to one float s: that piece is empty
      // (lo == hi) and never evaluated.  The clamp keeps absurd ones finite.
      const double slope = width > 0 ? std::clamp((double(to[1 + c]) - double(from[1 + c])) / width,
                                                  -double(kBig), double(kBig))
                                     : 0.0;
      rec[PRAY_TF_SLOPE + c] = float(slope);
      rec[PRAY_TF_SLOPE_LO + c] = float(slope - double(float(slope)));
      if (c < 3) colour_slope = std::max(colour_slope, std::fabs(slope));
    }
    rec[PRAY_TF_COLOUR_SLOPE] = float(colour_slope);
  }
  return out;
}

int transfer_table_points(const std::vector<float>& table) {
  if (table.size() < PRAY_TF_RECORD) return 0;
  return int((table.size() - PRAY_TF_RECORD) / (5 + PRAY_TF_RECORD));  // 5n + R (n + 1)
}

std::vector<float> TransferFunction::packed(double density) const {
  std::vector<float> out;
  out.reserve(points.size() * 5);
  for (const auto& p : points)
    out.insert(out.end(), {float(p.s), float(p.r), float(p.g), float(p.b), float(p.a * density)});
  return pack_transfer_table(out);
}

}  // namespace pray
