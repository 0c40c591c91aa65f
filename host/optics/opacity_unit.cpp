#include "optics/opacity_unit.h"

#include <cmath>

namespace pray {

double default_opacity_unit_distance(const TetMesh& mesh) {
  double d2 = 0;
  for (size_t k = 0; k < 3; ++k) {
    const double side = mesh.bounds.hi[k] - mesh.bounds.lo[k];
    d2 += side * side;
  }
  const double diagonal = std::sqrt(d2);
  if (!(diagonal > 0) || !std::isfinite(diagonal)) return 1.0;
  const double cells = std::cbrt(double(mesh.tets.size()));
  return cells > 0 ? diagonal / cells : diagonal;
}

}  // namespace pray
