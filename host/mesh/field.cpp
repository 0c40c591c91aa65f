#include "mesh/field.h"

#include <cctype>
#include <cmath>

#include "util/error.h"
#include "util/text_reader.h"

namespace pray {
namespace {

// "magnitude|x|y|z" for 3 components, "magnitude|0|1|...|5" for others.
std::string component_choices(int64_t components) {
  std::string s = "magnitude";
  for (int64_t k = 0; k < components && k < 10; ++k)
    s += "|" + (components <= 3 ? std::string(1, char('x' + k)) : std::to_string(k));
  return components > 10 ? s + "|..." : s;
}

std::string label_of(const std::string& name, int component, int64_t components) {
  if (component == kWholeScalar) return name;
  if (component == kMagnitude) return name + " Magnitude";
  if (components <= 3) return name + " " + std::string(1, char('X' + component));
  return name + " " + std::to_string(component);
}

}  // namespace

const char* association_name(Association a) {
  return a == Association::Point ? "point" : "cell";
}

FieldName parse_field_name(const std::string& text) {
  const size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) return {text};
  std::string suffix;
  for (const char c : text.substr(colon + 1))
    suffix += char(std::tolower(static_cast<unsigned char>(c)));
  FieldName f{text.substr(0, colon)};
  if (suffix == "magnitude" || suffix == "mag") {
    f.component = kMagnitude;
  } else if (suffix.size() == 1 && suffix[0] >= 'x' && suffix[0] <= 'z') {
    f.component = suffix[0] - 'x';
  } else if (suffix.size() <= 6 && suffix.find_first_not_of("0123456789") == std::string::npos) {
    f.component = std::stoi(suffix);
  } else {
    return {text};  // not a component: a name with a colon in it
  }
  return f;
}

double tuple_scalar(const double* tuple, int64_t components, int component) {
  if (component >= 0) return tuple[component];
  if (component == kWholeScalar && components == 1) return tuple[0];
  double sum = 0;
  for (int64_t k = 0; k < components; ++k) sum += tuple[k] * tuple[k];
  return std::sqrt(sum);
}

FieldChoice::FieldChoice(const std::string& wanted)
    : wanted_(parse_field_name(wanted)), asked_(wanted) {}

bool FieldChoice::offer(Association a, const std::string& name, const std::string& why_not,
                        int64_t components) {
  const std::string cell = a == Association::Cell ? " (cell)" : "";
  if (!why_not.empty()) {
    unusable_.push_back(name + " (" + (a == Association::Cell ? "cell data, " : "") + why_not +
                        ")");
    return false;
  }
  const bool named = !wanted_.array.empty() && wanted_.array == name;
  int component = wanted_.component;
  if (components != 1) {
    candidates_.push_back(name + ":" + component_choices(components) + cell);
    if (!named) {
      unusable_.push_back(name + " (" + (a == Association::Cell ? "cell data, " : "") +
                          std::to_string(components) + " components)");
      return false;
    }
    if (component == kWholeScalar) component = kMagnitude;  // ParaView's default for vectors
  } else {
    candidates_.push_back(name + cell);
    if (component == 0) component = kWholeScalar;
  }
  if (!wanted_.array.empty() && !named) return false;
  if (component >= components) {
    bad_component_ = "array " + name + cell + " has " + std::to_string(components) +
                     (components == 1 ? " component" : " components") + ": no component '" +
                     asked_.substr(asked_.rfind(':') + 1) + "' (" + name + ":" +
                     component_choices(components) + ")";
    return false;
  }
  // Point data wins over cell data of the same name (or, without --field,
  // over any cell data); otherwise the first in file order.
  const bool take =
      !taken_.found || (taken_.association == Association::Cell && a == Association::Point);
  if (take) taken_component_ = component, offered_components_ = components;
  return take;
}

void FieldChoice::keep(Association a, const std::string& name, std::vector<float> values) {
  taken_.found = true;
  taken_.association = a;
  taken_.name = name;
  taken_.components = offered_components_;
  taken_.component = taken_component_;
  taken_.label = label_of(name, taken_component_, offered_components_);
  taken_.values = std::move(values);
}

FieldChoice::Result FieldChoice::finish(const std::string& path) {
  // Point data first, then cell data (each in file order).
  std::string names, cells;
  for (const auto& n : candidates_) {
    std::string& list = n.size() > 7 && n.compare(n.size() - 7, 7, " (cell)") == 0 ? cells : names;
    list += (list.empty() ? "" : ", ") + n;
  }
  if (!cells.empty()) names += (names.empty() ? "" : ", ") + cells;
  const std::string& wanted = wanted_.array;
  if (!wanted.empty() && !taken_.found) {
    if (!bad_component_.empty()) throw InputError(text::printable(path + ": " + bad_component_));
    std::string unusable;
    for (const auto& n : unusable_)
      if (n.compare(0, wanted.size() + 2, wanted + " (") == 0) unusable = n;
    throw InputError(text::printable(
        path + ": " +
        (unusable.empty() ? "no point- or cell-data array named '" + wanted + "'"
                          : "array " + unusable + " is not a scalar field") +
        (names.empty() ? " (the file has no numeric arrays)" : " (available: " + names + ")")));
  }
  if (!wanted.empty() && taken_.found && taken_.components > 1 && wanted_.component == kWholeScalar)
    taken_.note = text::printable(path + ": array '" + taken_.name + "' has " +
                                  std::to_string(taken_.components) +
                                  " components: rendering its magnitude (" + taken_.name + ":" +
                                  component_choices(taken_.components) + " picks one)");
  if (wanted.empty() && taken_.found && taken_.association == Association::Cell)
    taken_.note = text::printable(path + ": no point data: rendering cell array '" + taken_.name +
                                  "', constant per cell (--field picks another, --cell-to-point "
                                  "averages it onto the points)");
  if (wanted.empty() && !taken_.found) {
    std::string others;
    for (const auto& n : unusable_) others += (others.empty() ? "" : ", ") + n;
    taken_.note = text::printable(
        path + ": " +
        (others.empty() ? std::string("no data arrays")
                        : "no 1-component data array (the file has " + others +
                              "; --field NAME or NAME:x picks a vector's magnitude or component)") +
        ": rendering the geometry with a constant scalar (the middle of the transfer function)");
  }
  return std::move(taken_);
}

}  // namespace pray
