// host/optics/opacity_unit.h — the opacity unit distance: the length over
// which a transfer function's extinction `a` is given (vtkVolumeProperty's
// ScalarOpacityUnitDistance).  A ray through a length L of constant `a`
// keeps exp(-a * density * L / unit) of the light behind it, so a mesh
// scaled by k, whose default unit is scaled by k too, gives the same picture.
#pragma once

#include "mesh/mesh.h"

namespace pray {

// ParaView's default for a dataset (vtkSMBoundsDomain, mode
// "approximate_cell_length"): the diagonal of the bounding box over the cube
// root of the number of cells, here tetrahedra; the diagonal alone without
// cells, 1 for a mesh of no extent.
double default_opacity_unit_distance(const TetMesh& mesh);

}  // namespace pray
