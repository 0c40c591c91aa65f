// host/mesh/field.h — the data arrays of a mesh file, and which of them
// becomes the scalar that pray renders.
//
// Owns: ArrayInfo (what `pray info` lists: point or cell, name, components,
// range), the choice rules shared by the .vtk and .vtu loaders (--field
// NAME finds point or cell data, point data first; without --field the
// first one-component point array, else the first one-component cell array,
// said once; a file with no usable array says so once) and the messages of
// a missing or unusable --field.  Knows nothing of file layouts.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace pray {

enum class Association { Point, Cell };

// "point" or "cell".
const char* association_name(Association a);

struct ArrayInfo {
  Association association = Association::Point;
  std::string name;
  int64_t components = 1;
  bool numeric = true;
  double min = 0, max = 0;  // over the finite values of every component; NaN when none
};

// What the caller asks of the scalar.
struct FieldRequest {
  std::string name;            // --field ("" = the rules above)
  bool cell_to_point = false;  // --cell-to-point: cell data averaged onto the points
  bool list_arrays = false;    // read every array's range (pray info), not only the scalar's
  bool quiet = false;          // no warnings (a series' later files: said for the first)
};

// The scalar's array chosen among a file's arrays, offered in file order.
class FieldChoice {
 public:
  explicit FieldChoice(std::string wanted) : wanted_(std::move(wanted)) {}

  // True if this array's values should be read and passed to keep().
  // `why_not` says why the array cannot be the scalar ("3 components", "not
  // numeric"; "" if it can).
  bool offer(Association a, const std::string& name, const std::string& why_not);
  // The values of the array offer() asked for (one per point or per cell).
  void keep(Association a, const std::string& name, std::vector<float> values);

  struct Result {
    bool found = false;
    Association association = Association::Point;
    std::string name;
    std::vector<float> values;
    // Without --field: what to say once the file has loaded (a warning),
    // when the scalar is cell data chosen by default or there is none.
    std::string note;
  };
  // Once every array was offered: throws InputError when --field named no
  // usable array.
  Result finish(const std::string& path);

 private:
  std::string wanted_;
  Result taken_;
  std::vector<std::string> candidates_, unusable_;
};

}  // namespace pray
