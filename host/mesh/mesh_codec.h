// host/mesh/mesh_codec.h — a render-ready mesh as bytes, for the broadcast
// from rank 0 to ranks that cannot read the mesh file (docs/cluster.md).
// Owns: the byte layout of a TetMesh (util/wire.h) and the checks that keep a
// decoded mesh's ids in range.  The MPI layer moves the bytes, never the mesh.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "mesh/mesh.h"

namespace pray {

std::vector<uint8_t> encode_mesh(const TetMesh& mesh);
// Throws std::runtime_error on a short, malformed or out-of-range message.
TetMesh decode_mesh(const uint8_t* data, size_t size);

}  // namespace pray
