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

  // 5 floats per point (s, r, g, b, a * density), the layout of tf.h.
  std::vector<float> packed(double density) const;
  int size() const { return int(points.size()); }
};

// A preset (grey, rainbow, fire, bands) or a file.  Throws InputError.
TransferFunction load_transfer_function(const std::string& preset_or_path);
std::vector<std::string> transfer_function_presets();

}  // namespace pray
