#include "optics/transfer_function.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string_view>

#include "shared/types.h"
#include "util/error.h"
#include "util/text_reader.h"

namespace pray {
namespace {

constexpr int kMaxPoints = kMaxTransferPoints;

// pray's own presets.  Their extinction is per opacity unit distance (about
// a cell of the mesh, optics/opacity_unit.h): a tenth of a unit's worth at
// the top of grey, rainbow and fire is a translucent cloud; the bands are
// opaque within a fraction of a cell.
TransferFunction own_preset(const std::string& name) {
  TransferFunction tf;
  tf.name = name;
  if (name == "grey") {
    tf.points = {{0.0, 0.0, 0.0, 0.0, 0.0}, {1.0, 1.0, 1.0, 1.0, 0.4}};
  } else if (name == "rainbow") {
    tf.points = {{0.00, 0.10, 0.00, 0.60, 0.00}, {0.20, 0.00, 0.40, 1.00, 0.06},
                 {0.40, 0.00, 0.90, 0.60, 0.12}, {0.60, 0.60, 1.00, 0.00, 0.18},
                 {0.80, 1.00, 0.60, 0.00, 0.26}, {1.00, 1.00, 0.05, 0.00, 0.40}};
  } else if (name == "fire") {
    tf.points = {{0.00, 0.00, 0.00, 0.00, 0.00},
                 {0.30, 0.50, 0.00, 0.00, 0.08},
                 {0.60, 1.00, 0.35, 0.00, 0.20},
                 {0.85, 1.00, 0.80, 0.10, 0.35},
                 {1.00, 1.00, 1.00, 0.85, 0.50}};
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
  }
  return tf;
}

constexpr const char* kOwnPresets[] = {"grey", "rainbow", "fire", "bands"};

bool names_a_file(const std::string& name) {
  std::string lower;
  for (const char c : name) lower += char(std::tolower(static_cast<unsigned char>(c)));
  const auto ends = [&](const std::string& tail) {
    return lower.size() >= tail.size() &&
           lower.compare(lower.size() - tail.size(), tail.size(), tail) == 0;
  };
  return name.find('/') != std::string::npos || ends(".json") || ends(".tf");
}

// One colour channel's or the opacity's error bound of the reduction at the
// samples: under half an 8-bit step (1/512), with room for the curve between
// two samples.
constexpr double kColourTolerance = 0.8 / 512;

// Douglas-Peucker over the samples: the fewest that keep every dropped
// sample within `tol` (colour) and `tol_a` (extinction) of the line between
// the kept ones.
void reduce(const std::vector<ControlPoint>& in, size_t i, size_t j, double tol, double tol_a,
            std::vector<char>& keep) {
  if (j <= i + 1) return;
  double worst = 0;
  size_t at = i;
  const ControlPoint& p = in[i];
  const ControlPoint& q = in[j];
  for (size_t k = i + 1; k < j; ++k) {
    const double w = (in[k].s - p.s) / (q.s - p.s);
    const auto err = [&](double a, double b, double v) { return std::fabs(a + w * (b - a) - v); };
    const double e = std::max({err(p.r, q.r, in[k].r) / tol, err(p.g, q.g, in[k].g) / tol,
                               err(p.b, q.b, in[k].b) / tol, err(p.a, q.a, in[k].a) / tol_a});
    if (e > worst) worst = e, at = k;
  }
  if (worst <= 1) return;
  keep[at] = 1;
  reduce(in, i, at, tol, tol_a, keep);
  reduce(in, at, j, tol, tol_a, keep);
}

std::vector<ControlPoint> reduced(const std::vector<ControlPoint>& samples) {
  double top = 0;
  for (const auto& p : samples) top = std::max(top, p.a);
  double tol = kColourTolerance;
  for (;;) {
    std::vector<char> keep(samples.size(), 0);
    keep.front() = keep.back() = 1;
    reduce(samples, 0, samples.size() - 1, tol, top > 0 ? top * tol : 1.0, keep);
    std::vector<ControlPoint> out;
    for (size_t k = 0; k < samples.size(); ++k)
      if (keep[k]) out.push_back(samples[k]);
    if (out.size() <= size_t(kMaxPoints)) return out;
    tol *= 2;
  }
}

// A ParaView colour-map JSON: a list holding one object (or the object),
// "RGBPoints" x r g b ..., optional "ColorSpace" and opacity "Points"
// x a midpoint sharpness ..., x in data units.
TransferFunction read_json(const std::string& path, const std::string& bytes, double lo,
                           double hi) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(bytes);
  } catch (const nlohmann::json::parse_error& e) {
    std::string what = e.what();
    throw InputError(path + ": not JSON (" + what.substr(what.find(']') + 2) + ")");
  }
  const auto fail = [&](const std::string& problem) { throw InputError(path + ": " + problem); };
  if (doc.is_array()) {
    if (doc.empty()) fail("an empty list: expected one colour map (ParaView's Export Preset)");
    doc = doc[0];
  }
  if (!doc.is_object()) fail("expected a colour map object with \"RGBPoints\"");
  if (!doc.contains("RGBPoints")) {
    if (doc.contains("IndexedColors"))
      fail("a categorical colour map (IndexedColors): pray reads RGBPoints only");
    fail("no \"RGBPoints\" (x r g b ...)");
  }
  const auto numbers = [&](const char* key, size_t group) {
    const nlohmann::json& v = doc[key];
    if (!v.is_array()) fail(std::string("\"") + key + "\" is not a list of numbers");
    std::vector<double> out;
    for (const auto& item : v) {
      if (!item.is_number()) fail(std::string("\"") + key + "\": an entry is not a number");
      const double x = item.get<double>();
      if (!std::isfinite(x)) fail(std::string("\"") + key + "\": an entry is not finite");
      out.push_back(x);
    }
    if (out.empty() || out.size() % group != 0)
      fail(std::string("\"") + key + "\": " + std::to_string(out.size()) + " numbers, not " +
           std::to_string(group) + " per point");
    return out;
  };
  ColourMap colours;
  colours.name =
      doc.contains("Name") && doc["Name"].is_string() ? doc["Name"].get<std::string>() : path;
  if (doc.contains("ColorSpace")) {
    const nlohmann::json& cs = doc["ColorSpace"];
    if (!cs.is_string() || !parse_colour_space(cs.get<std::string>(), colours.space))
      fail("ColorSpace " + text::printable(cs.dump()) + " is not RGB, HSV, Lab or Diverging");
  }
  const double width = hi - lo;
  const auto to_s = [&](double x) { return width > 0 ? (x - lo) / width : 0.5; };
  const std::vector<double> rgb = numbers("RGBPoints", 4);
  for (size_t k = 0; k < rgb.size(); k += 4) {
    for (size_t c = 1; c < 4; ++c)
      if (rgb[k + c] < 0 || rgb[k + c] > 1) fail("RGBPoints: colour must lie in [0, 1]");
    // Two points at one x are a step; never three.
    if (k > 0 && (rgb[k] < rgb[k - 4] || (k > 4 && rgb[k] == rgb[k - 8])))
      fail("RGBPoints: x must not decrease from point to point, nor repeat twice (at x = " +
           text::format_real(rgb[k]) + ")");
    colours.points.push_back({to_s(rgb[k]), rgb[k + 1], rgb[k + 2], rgb[k + 3]});
  }
  if (colours.points.size() > size_t(1) << 16) fail("RGBPoints: more than 65536 points");
  std::vector<OpacityNode> opacity;
  if (doc.contains("Points")) {
    const std::vector<double> a = numbers("Points", 4);
    for (size_t k = 0; k < a.size(); k += 4) {
      if (a[k + 1] < 0 || a[k + 1] > 1) fail("Points: opacity must lie in [0, 1]");
      if (!(a[k + 2] > 0 && a[k + 2] < 1)) fail("Points: midpoint must lie in (0, 1)");
      if (a[k + 3] < 0 || a[k + 3] > 1) fail("Points: sharpness must lie in [0, 1]");
      if (k > 0 && !(a[k] > a[k - 4]))
        fail("Points: x must increase strictly from point to point (at x = " +
             text::format_real(a[k]) + ")");
      opacity.push_back({to_s(a[k]), a[k + 1], a[k + 2], a[k + 3]});
    }
    if (opacity.size() > size_t(1) << 16) fail("Points: more than 65536 points");
  }
  TransferFunction tf = transfer_function_of(path, colours, opacity.empty() ? nullptr : &opacity);
  return tf;
}

// The file through the mesh loaders' reader: read in one go (a FIFO, a
// device or a directory is refused instead of read forever), whole-token
// numbers, and "<path>: line <n>: <problem>" messages.
TransferFunction read_file(const std::string& path, double lo, double hi) {
  std::string bytes;
  try {
    // 256 control points of five numbers fit in a few KiB, ParaView's JSON
    // of 256 points in ten; 1 MiB leaves room for comments, and keeps a 10
    // GB file from being read at all.
    bytes = text::read_whole_file(path, uint64_t(1) << 20);
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) +
                     " (transfer function presets: grey, rainbow, fire, bands, viridis, \"Cool "
                     "to Warm\", ... : pray render --help lists them)");
  }
  const size_t first = bytes.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && (bytes[first] == '[' || bytes[first] == '{'))
    return read_json(path, bytes, lo, hi);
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
    // a * --density / unit distance becomes a float in the kernels' table.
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

double opacity_at(const std::vector<OpacityNode>& nodes, double s) {
  if (nodes.empty()) return 0;
  if (!(s > nodes.front().s)) return nodes.front().a;
  if (s >= nodes.back().s) return nodes.back().a;
  size_t i = 1;
  while (nodes[i].s <= s) ++i;
  const OpacityNode& n0 = nodes[i - 1];
  const OpacityNode& n1 = nodes[i];
  double t = (s - n0.s) / (n1.s - n0.s);
  // The midpoint moves where the value is halfway (a linear map of t each side).
  t = t < n0.midpoint ? 0.5 * t / n0.midpoint : 0.5 + 0.5 * (t - n0.midpoint) / (1 - n0.midpoint);
  const double y0 = n0.a, y1 = n1.a;
  if (n0.sharpness > 0.99) return t < 0.5 ? y0 : y1;
  if (n0.sharpness < 0.01) return (1 - t) * y0 + t * y1;
  // vtkPiecewiseFunction: t pushed towards the ends by the sharpness, then
  // a Hermite curve whose end slopes shrink as the sharpness grows.
  if (t < 0.5)
    t = 0.5 * std::pow(t * 2, 1 + 10 * n0.sharpness);
  else if (t > 0.5)
    t = 1 - 0.5 * std::pow((1 - t) * 2, 1 + 10 * n0.sharpness);
  const double tt = t * t, ttt = tt * t;
  const double h1 = 2 * ttt - 3 * tt + 1, h2 = -2 * ttt + 3 * tt, h3 = ttt - 2 * tt + t,
               h4 = ttt - tt;
  const double slope = (1 - n0.sharpness) * (y1 - y0);
  const double v = h1 * y0 + h2 * y1 + h3 * slope + h4 * slope;
  return std::clamp(v, std::min(y0, y1), std::max(y0, y1));
}

TransferFunction transfer_function_of(const std::string& name, const ColourMap& colours,
                                      const std::vector<OpacityNode>* opacity) {
  // The breakpoints inside [0, 1]: where a piece of either function starts.
  std::vector<double> at{0.0, 1.0};
  for (size_t k = 0; k < colours.points.size(); ++k) {
    const double x = colours.points[k][0];
    if (x > 0 && x < 1) at.push_back(x);
    // A step (two points at one x): its left side just before it.
    constexpr double kStep = 1e-6;
    if (k > 0 && colours.points[k - 1][0] == x && x - kStep > 0 && x <= 1) at.push_back(x - kStep);
  }
  bool linear_opacity = true;
  if (opacity)
    for (const auto& n : *opacity) {
      if (n.s > 0 && n.s < 1) at.push_back(n.s);
      linear_opacity = linear_opacity && n.midpoint == 0.5 && n.sharpness < 0.01;
    }
  std::sort(at.begin(), at.end());
  at.erase(std::unique(at.begin(), at.end()), at.end());
  // Between breakpoints the colour is linear in RGB only in the RGB space,
  // the opacity only without midpoints and sharpness: sample the others.
  const bool exact = colours.space == ColourSpace::Rgb && linear_opacity;
  std::vector<double> s_values;
  // Samples per piece where not linear: at least 16, some 4096 in all.
  const int per_piece = std::max(16, int(4096 / at.size()));
  for (size_t k = 0; k < at.size(); ++k) {
    s_values.push_back(at[k]);
    if (exact || k + 1 == at.size()) continue;
    for (int j = 1; j < per_piece; ++j)
      s_values.push_back(at[k] + (at[k + 1] - at[k]) * j / per_piece);
  }
  std::vector<ControlPoint> samples;
  for (const double s : s_values) {
    const Rgb c = colours.at(s);
    const double a = opacity ? opacity_at(*opacity, s) : kColourMapRampTop * s;
    samples.push_back({s, c[0], c[1], c[2], a});
  }
  TransferFunction tf;
  tf.name = name;
  tf.points = exact && samples.size() <= size_t(kMaxPoints) ? samples : reduced(samples);
  return tf;
}

std::vector<std::string> transfer_function_presets() {
  std::vector<std::string> names(std::begin(kOwnPresets), std::end(kOwnPresets));
  for (const auto& n : paraview_colour_map_names()) names.push_back(n);
  return names;
}

bool is_transfer_function_preset(const std::string& name) {
  if (!own_preset(name).points.empty()) return true;
  return !names_a_file(name) && find_paraview_colour_map(name) != nullptr;
}

TransferFunction load_transfer_function(const std::string& preset_or_path, double range_lo,
                                        double range_hi) {
  TransferFunction tf = own_preset(preset_or_path);
  if (!tf.points.empty()) return tf;
  if (!names_a_file(preset_or_path))
    if (const ColourMapData* data = find_paraview_colour_map(preset_or_path))
      return transfer_function_of(data->name, colour_map_of(*data), nullptr);
  return read_file(preset_or_path, range_lo, range_hi);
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

Rgb TransferFunction::colour_at(double s) const {
  if (points.empty()) return {0, 0, 0};
  if (!(s > points.front().s)) return {points.front().r, points.front().g, points.front().b};
  if (s >= points.back().s) return {points.back().r, points.back().g, points.back().b};
  size_t k = 1;
  while (points[k].s <= s) ++k;
  const ControlPoint& p = points[k - 1];
  const ControlPoint& q = points[k];
  const double w = (s - p.s) / (q.s - p.s);
  return {p.r + w * (q.r - p.r), p.g + w * (q.g - p.g), p.b + w * (q.b - p.b)};
}

std::vector<float> TransferFunction::packed(double density) const {
  std::vector<float> out;
  out.reserve(points.size() * 5);
  for (const auto& p : points)
    out.insert(out.end(), {float(p.s), float(p.r), float(p.g), float(p.b), float(p.a * density)});
  return pack_transfer_table(out);
}

}  // namespace pray
