// host/optics/transfer_function.h — piecewise-linear RGBA transfer functions.
// Owns: pray's presets (grey, rainbow, fire, bands), ParaView's colour maps
// as presets (colour_maps.h) with a linear opacity ramp, ParaView's exported
// colour-map JSON (RGBPoints and opacity Points in data units), the .tf text
// format (docs/cli.md: `s r g b a` per line, `#` comments, s in [0, 1] over
// the scalar range), their reduction to at most 256 control points in RGB,
// and the packed table the kernels read (tf.h).  Every extinction `a` is per
// opacity unit distance (optics/opacity_unit.h), before --density; the
// evaluation itself lives once, in kernels/shared/tf.h.
#pragma once

#include <string>
#include <vector>

#include "optics/colour_maps.h"

namespace pray {

struct ControlPoint {
  double s, r, g, b, a;
};

struct TransferFunction {
  std::string name;                  // preset name or file path
  std::vector<ControlPoint> points;  // strictly increasing s in [0, 1]

  // The table the kernels read (tf.h): 5 floats per point (s, r, g, b,
  // a * density), then the piece records (pack_transfer_table).
  std::vector<float> packed(double density) const;
  int size() const { return int(points.size()); }
  // The colour at s, linear between the control points (what is rendered).
  Rgb colour_at(double s) const;
};

// The table of tf.h from n control points of 5 floats (s strictly
// increasing): the points, then the n + 1 piece records (their range, value at
// the origin, slope and colour slope) that make a lookup division-free.
std::vector<float> pack_transfer_table(const std::vector<float>& points);
// The number of control points of such a table.
int transfer_table_points(const std::vector<float>& table);

// The most control points a transfer function has (the kernels' table).
constexpr int kMaxTransferPoints = 256;

// The default of --tf.
inline constexpr const char* kDefaultTransferFunction = "Cool to Warm";

// The extinction per opacity unit distance at the top of the ramp a colour
// map without opacity gets (a = s times it: ParaView's default opacity, 0 at
// the bottom of the range, 1 at the top).
constexpr double kColourMapRampTop = 1.0;

// True when `name` is a preset: pray's own or ParaView's (colour_maps.h,
// with forgiving spelling).  Names with a '/' or ending in .json or .tf are
// files.  load_transfer_function reads any other name as a file.
bool is_transfer_function_preset(const std::string& name);

// A preset, a ParaView colour-map JSON (.json) or a .tf file.  The JSON's x
// are data values: [range_lo, range_hi] (the values the mesh's s = 0 and 1
// stand for) places them, and the map is cut to that range.  Throws
// InputError with one line naming the file and the problem.
TransferFunction load_transfer_function(const std::string& preset_or_path, double range_lo = 0,
                                        double range_hi = 1);

// A colour map (x over s in [0, 1]) with its opacity: `opacity` points of
// (s, a, midpoint, sharpness) as vtkPiecewiseFunction's nodes (a per opacity
// unit distance), or none: the ramp a = kColourMapRampTop * s.  Colours
// interpolated in a space other than RGB, and opacity that is not linear
// between nodes, are sampled and reduced to at most kMaxTransferPoints in RGB
// within half an 8-bit step (1/512) of the exact colour.
struct OpacityNode {
  double s, a, midpoint = 0.5, sharpness = 0;
};
TransferFunction transfer_function_of(const std::string& name, const ColourMap& colours,
                                      const std::vector<OpacityNode>* opacity);

// vtkPiecewiseFunction::GetValue: linear between nodes for midpoint 0.5 and
// sharpness 0, else VTK's midpoint shift and sharpened Hermite curve;
// constant beyond the ends.
double opacity_at(const std::vector<OpacityNode>& nodes, double s);

// Every preset name: pray's own, then ParaView's.
std::vector<std::string> transfer_function_presets();

}  // namespace pray
