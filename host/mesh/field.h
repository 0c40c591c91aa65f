// host/mesh/field.h — the data arrays of a mesh file, and which of them
// becomes the scalar that pray renders.
//
// Owns: ArrayInfo (what `pray info` lists: point or cell, name, components,
// range), the choice rules shared by the .vtk and .vtu loaders (--field
// NAME finds point or cell data, point data first; NAME:magnitude, NAME:x|y|z
// or NAME:0|1|2... takes a vector array's magnitude or one component, NAME
// alone a vector's magnitude (ParaView's default); without --field the first
// one-component point array, else the first one-component cell array, said
// once; a file with no usable array says so once) and the messages of a
// missing or unusable --field.  Knows nothing of file layouts.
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

// Which value of a tuple the scalar is: the only one, the magnitude, or a
// component (0, 1, 2, ...).
constexpr int kWholeScalar = -2, kMagnitude = -1;

// --field "NAME", "NAME:magnitude", "NAME:x" ... into the array's name and
// kWholeScalar, kMagnitude or the component; a suffix that names no
// component stays part of the name.
struct FieldName {
  std::string array;
  int component = kWholeScalar;
};
FieldName parse_field_name(const std::string& text);

// The scalar of one tuple of `components` values for `component`
// (kWholeScalar and a one-value tuple: the value).
double tuple_scalar(const double* tuple, int64_t components, int component);

// The scalar's array chosen among a file's arrays, offered in file order.
class FieldChoice {
 public:
  explicit FieldChoice(const std::string& wanted);

  // True if this array's values should be read and passed to keep():
  // `components` values a tuple, reduced by tuple_scalar(result component).
  // `why_not` says why the array cannot be the scalar ("not numeric"; "" if
  // it can); an array of several components is the scalar only when --field
  // names it.
  bool offer(Association a, const std::string& name, const std::string& why_not,
             int64_t components = 1);
  // The values of the array offer() asked for (one per point or per cell).
  void keep(Association a, const std::string& name, std::vector<float> values);
  // The tuple reduction of the array offer() last accepted.
  int component() const { return taken_component_; }

  struct Result {
    bool found = false;
    Association association = Association::Point;
    std::string name;   // the array's name
    std::string label;  // the scalar's: the name, "velocity Magnitude", "velocity X", ...
    int64_t components = 1;
    int component = kWholeScalar;
    std::vector<float> values;
    // Without --field: what to say once the file has loaded (a warning),
    // when the scalar is cell data chosen by default or there is none.
    std::string note;
  };
  // Once every array was offered: throws InputError when --field named no
  // usable array.
  Result finish(const std::string& path);

 private:
  FieldName wanted_;
  std::string asked_;  // --field as given
  int taken_component_ = kWholeScalar;
  int64_t offered_components_ = 1;
  Result taken_;
  std::vector<std::string> candidates_, unusable_;
  std::string bad_component_;  // --field NAME:K with K past the array's components
};

}  // namespace pray
