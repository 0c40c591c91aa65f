#include "mesh/field.h"

#include "util/error.h"
#include "util/text_reader.h"

namespace pray {

const char* association_name(Association a) {
  return a == Association::Point ? "point" : "cell";
}

bool FieldChoice::offer(Association a, const std::string& name, const std::string& why_not) {
  const std::string label = a == Association::Point ? name : name + " (cell)";
  if (!why_not.empty()) {
    unusable_.push_back(name + " (" + (a == Association::Cell ? "cell data, " : "") + why_not +
                        ")");
    return false;
  }
  candidates_.push_back(label);
  if (!wanted_.empty() && wanted_ != name) return false;
  // Point data wins over cell data of the same name (or, without --field,
  // over any cell data); otherwise the first in file order.
  if (!taken_.found) return true;
  return taken_.association == Association::Cell && a == Association::Point;
}

void FieldChoice::keep(Association a, const std::string& name, std::vector<float> values) {
  taken_.found = true;
  taken_.association = a;
  taken_.name = name;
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
  if (!wanted_.empty() && !taken_.found) {
    std::string unusable;
    for (const auto& n : unusable_)
      if (n.compare(0, wanted_.size() + 2, wanted_ + " (") == 0) unusable = n;
    throw InputError(text::printable(
        path + ": " +
        (unusable.empty() ? "no point- or cell-data array named '" + wanted_ + "'"
                          : "array " + unusable + " is not a scalar field") +
        (names.empty() ? " (the file has no 1-component arrays)" : " (available: " + names + ")")));
  }
  if (wanted_.empty() && taken_.found && taken_.association == Association::Cell)
    taken_.note = text::printable(path + ": no point data: rendering cell array '" + taken_.name +
                                  "', constant per cell (--field picks another, --cell-to-point "
                                  "averages it onto the points)");
  if (wanted_.empty() && !taken_.found) {
    std::string others;
    for (const auto& n : unusable_) others += (others.empty() ? "" : ", ") + n;
    taken_.note = text::printable(
        path + ": " +
        (others.empty() ? std::string("no data arrays")
                        : "no 1-component data array (the file has " + others + ")") +
        ": the scalar is 0 everywhere");
  }
  return std::move(taken_);
}

}  // namespace pray
