// host/optics/preintegration.h — the table of the pre-integrated integrator
// (Engel, Kraus, Ertl 2001).  Owns: building, for a transfer function and a
// reference segment length L0, the n x n table over (s_front, s_back) of the
// mean extinction (exact: the piecewise-linear a integrated over [s_f, s_b])
// and the effective colour C(L0) / (1 - exp(-a_mean L0)), with C(L0) from the
// shared exact integrator in double.  The lookup lives in
// kernels/shared/integrate.h.
#pragma once

#include <vector>

#include "mesh/mesh.h"

namespace pray {

// 4 floats per entry, row-major [front][back], s = index / (n - 1).
std::vector<float> build_preintegration_table(const std::vector<float>& packed_tf, int n,
                                              double segment_length);

// A length typical of the mesh's tet segments: 0.6 x the cube root of the
// mean tetrahedron volume (the mean chord of a regular tet is about that).
double characteristic_segment_length(const TetMesh& mesh);

}  // namespace pray
