// host/optics/visibility.h — which tetrahedra the transfer function can see.
// Owns: the test that a tet can add colour or absorb: the packed transfer
// function's extinction (density applied) is non-zero somewhere on the
// closed interval of its four vertex scalars (cell data: at the tet's own
// value).  The function is piecewise linear with non-negative extinction,
// so it is zero on an interval exactly
// when every piece that meets the interval has zero extinction at both its
// ends; the test keeps every tet that meets such a piece (conservative: a
// tet that only touches the zero end of a rising piece is kept too).
// tf_visible is the test as defined, VisibleRanges the same answers from
// the few intervals where the function can be non-zero, and visible_tets
// the mask of a mesh's visible tets.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh/mesh.h"
#include "mesh/submesh.h"

namespace pray {

// Whether extinction is non-zero anywhere on [lo, hi] of the table (tf.h
// layout: n control points of 5 floats, then the piece records).  The
// definition: VisibleRanges and visible_tets give its answers.
bool tf_visible(const std::vector<float>& packed_tf, int points, double lo, double hi);

// tf_visible's set as the few closed intervals it is: the pieces with a
// non-zero end, and below the first point and above the last the clamped
// ends when non-zero, merged where they touch or overlap, in increasing
// order with gaps between them.  An interval [lo, hi] meets one of them
// exactly when tf_visible says so (the ends are the table's own values and
// no arithmetic is done on them), in a compare or two instead of a pass over
// the table.
class VisibleRanges {
 public:
  // The table's s must not decrease (throws std::invalid_argument).
  VisibleRanges(const std::vector<float>& packed_tf, int points);

  // tf_visible(packed_tf, points, lo, hi) for lo <= hi (false when either is
  // NaN, as there).
  bool meets(double lo, double hi) const {
    for (const Range& r : ranges_) {
      if (r.lo > hi) return false;  // the later ones start later still
      if (r.hi >= lo) return true;
    }
    return false;
  }
  // Whether one of them meets every interval [lo, hi] with hi >= low and
  // lo <= high: one that starts at or below `low` and ends at or above
  // `high`.
  bool meets_every(double low, double high) const {
    for (const Range& r : ranges_)
      if (r.lo <= low && r.hi >= high) return true;
    return false;
  }
  size_t size() const { return ranges_.size(); }  // how many ranges

 private:
  struct Range {
    double lo, hi;  // closed; -inf / +inf below the first / above the last point
  };
  std::vector<Range> ranges_;
};

// The mask of the tets of the mesh the transfer function can see, as
// submesh takes it (TetBits, mesh/submesh.h).  Each tet's scalar interval is
// widened by `widen` on both sides: the kernels interpolate the scalar in
// float (an ulp or two past a vertex value) and a table integrator looks up
// neighbouring table cells.  In parallel.
TetBits visible_tets(const TetMesh& mesh, const std::vector<float>& packed_tf, int points,
                     double widen);

// How far the scalar the integrator reads may stray from a tet's vertex
// values: float rounding, or one table cell (1 / (n - 1)) for the
// preintegrated table of side n (0: no table).
double visibility_margin(int table_size);

}  // namespace pray
