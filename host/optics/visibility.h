// host/optics/visibility.h — which tetrahedra the transfer function can see.
// Owns: the test that a tet can add colour or absorb: the packed transfer
// function's extinction (density applied) is non-zero somewhere on the
// closed interval of its four vertex scalars (cell data: at the tet's own
// value).  The function is piecewise linear with non-negative extinction,
// so it is zero on an interval exactly
// when every piece that meets the interval has zero extinction at both its
// ends; the test keeps every tet that meets such a piece (conservative: a
// tet that only touches the zero end of a rising piece is kept too).
#pragma once

#include <cstdint>
#include <vector>

#include "mesh/mesh.h"

namespace pray {

// Whether extinction is non-zero anywhere on [lo, hi] of the table (tf.h
// layout: n control points of 5 floats, then the piece records).
bool tf_visible(const std::vector<float>& packed_tf, int points, double lo, double hi);

// 1 for each tet of the mesh the transfer function can see.  Each tet's
// scalar interval is widened by `widen` on both sides: the kernels
// interpolate the scalar in float (an ulp or two past a vertex value) and a
// table integrator looks up neighbouring table cells.  In parallel.
std::vector<uint8_t> visible_tets(const TetMesh& mesh, const std::vector<float>& packed_tf,
                                  int points, double widen);

// How far the scalar the integrator reads may stray from a tet's vertex
// values: float rounding, or one table cell (1 / (n - 1)) for the
// preintegrated table of side n (0: no table).
double visibility_margin(int table_size);

}  // namespace pray
