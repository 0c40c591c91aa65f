// host/optics/transfer_function.h — piecewise-linear RGBA transfer functions.
// Owns: presets, the text file format (SPEC.md: `s r g b a` per line, `#`
// comments, s in [0,1] over the scalar range, a = extinction per world unit
// before --density) and the packed table the kernels read (tf.h).
// The evaluation itself lives once, in kernels/shared/tf.h.
#pragma once

#include <string>
#include <vector>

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
};

// The table of tf.h from n control points of 5 floats (s strictly
// increasing): the points, then the n + 1 piece records (their range, value at
// the origin, slope and colour slope) that make a lookup division-free.
std::vector<float> pack_transfer_table(const std::vector<float>& points);
// The number of control points of such a table.
int transfer_table_points(const std::vector<float>& table);

// True when `name` is one of the presets (load_transfer_function reads any
// other name as a file).
bool is_transfer_function_preset(const std::string& name);
// A preset (grey, rainbow, fire, bands) or a file.  Throws InputError.
TransferFunction load_transfer_function(const std::string& preset_or_path);
std::vector<std::string> transfer_function_presets();

}  // namespace pray
