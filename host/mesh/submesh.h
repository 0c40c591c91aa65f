// host/mesh/submesh.h — the part of a mesh a renderer walks.
// Owns: the sub-mesh of the tets a mask keeps: kept tets renumbered in their
// order (the space-filling order stays), links to dropped tets cut (-1), and
// the boundary faces recomputed, so that a face between a kept and a dropped
// tet is a boundary face like the mesh's own and projection, entry lists and
// re-entry treat a dropped region as a hole.  Vertices, bounds, radius and
// the scalar range are the whole mesh's: the camera fitted to either is the
// same, and so are the scalars (and the perspective's near plane, which
// reads every vertex).
#pragma once

#include <cstdint>
#include <vector>

#include "mesh/mesh.h"

namespace pray {

// Which tets a sub-mesh keeps, a bit a tet: bit i % 64 of word i / 64 keeps
// tet i; (tets + 63) / 64 words, the bits past the last tet 0.
using TetBits = std::vector<uint64_t>;

// How many tets `keep` keeps.
size_t kept_tets(const TetBits& keep);

// The sub-mesh of the tets `keep` keeps.  The result has a fresh id
// (backends cache uploads by id).
TetMesh submesh(const TetMesh& mesh, const TetBits& keep);

}  // namespace pray
