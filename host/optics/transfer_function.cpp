#include "optics/transfer_function.h"

#include <cmath>
#include <string_view>

#include "mesh/mesh.h"
#include "mesh/text_reader.h"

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
    bytes = mesh_text::read_whole_file(path);
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) +
                     " (transfer function presets: grey, rainbow, fire, bands)");
  }
  mesh_text::TextReader in(path, bytes, /*hash_comments=*/true);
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
    if (v[4] > 1e30) in.fail("extinction " + mesh_text::format_real(v[4]) + " is too large");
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

TransferFunction load_transfer_function(const std::string& preset_or_path) {
  TransferFunction tf = preset(preset_or_path);
  if (!tf.points.empty()) return tf;
  return read_file(preset_or_path);
}

std::vector<float> TransferFunction::packed(double density) const {
  std::vector<float> out;
  out.reserve(points.size() * 5);
  for (const auto& p : points)
    out.insert(out.end(), {float(p.s), float(p.r), float(p.g), float(p.b), float(p.a * density)});
  return out;
}

}  // namespace pray
