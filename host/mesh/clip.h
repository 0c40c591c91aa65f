// host/mesh/clip.h — a mesh cut by a plane.
// Owns: the part of a render-ready mesh on the positive side of a plane, as
// a new render-ready mesh: tets wholly on that side kept, tets wholly off it
// dropped, and tets the plane cuts replaced by their positive part (a tet or
// a wedge, split conformingly by the wedge rule of vtk_cells.h so that
// neighbours share their faces), new vertices where the plane meets edges
// (one per edge, shared by every tet around it) with the scalar linear along
// the edge.  The cut faces become boundary faces.  Must not know about
// cameras or screens.
#pragma once

#include <array>

#include "mesh/mesh.h"

namespace pray {

// The part of `mesh` where dot(normal, p) > offset (a vertex on the plane
// counts as cut away: callers keep the plane off the vertices).  Scalars stay as
// normalised (no renormalisation over the part); cell data stays per cell.
// The part may be empty (no tets, no boundary faces).  Slivers the cut makes
// are kept (the traversal is robust to them), never refused.
TetMesh clip_mesh(const TetMesh& mesh, const std::array<double, 3>& normal, double offset);

}  // namespace pray
