// host/mesh/submesh.h — the part of a mesh a renderer walks.
// Owns: the sub-mesh of the tets a mask keeps: kept tets renumbered in their
// order (the space-filling order stays), links to dropped tets cut (-1), and
// the boundary faces recomputed, so that a face between a kept and a dropped
// tet is a boundary face like the mesh's own and projection, entry lists and
// re-entry treat a dropped region as a hole.  Vertices, bounds, radius and
// the scalar range are the whole mesh's: the camera fitted to either is the
// same, and so are the scalars.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh/mesh.h"

namespace pray {

// keep[i] != 0 keeps tet i (keep has one entry per tet).  The result has a
// fresh id (backends cache uploads by id).
TetMesh submesh(const TetMesh& mesh, const std::vector<uint8_t>& keep);

}  // namespace pray
