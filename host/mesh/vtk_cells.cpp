#include "mesh/vtk_cells.h"

#include <algorithm>

#include "util/log.h"

namespace pray {
namespace {

using S = CellShape;

constexpr VtkCellType kCellTypes[] = {
    {0, "empty cell", S::LowerDimension, 0, false},
    {1, "vertex", S::LowerDimension, 0, false},
    {2, "poly-vertex", S::LowerDimension, 0, false},
    {3, "line", S::LowerDimension, 0, false},
    {4, "poly-line", S::LowerDimension, 0, false},
    {5, "triangle", S::LowerDimension, 0, false},
    {6, "triangle strip", S::LowerDimension, 0, false},
    {7, "polygon", S::LowerDimension, 0, false},
    {8, "pixel", S::LowerDimension, 0, false},
    {9, "quad", S::LowerDimension, 0, false},
    {10, "tetrahedron", S::Tetra, 4, false},
    {11, "voxel", S::Voxel, 8, false},
    {12, "hexahedron", S::Hexahedron, 8, false},
    {13, "wedge", S::Wedge, 6, false},
    {14, "pyramid", S::Pyramid, 5, false},
    {15, "pentagonal prism", S::Unsupported, 10, false},
    {16, "hexagonal prism", S::Unsupported, 12, false},
    {21, "quadratic edge", S::LowerDimension, 0, true},
    {22, "quadratic triangle", S::LowerDimension, 0, true},
    {23, "quadratic quad", S::LowerDimension, 0, true},
    {24, "quadratic tetrahedron", S::Tetra, 10, true},
    {25, "quadratic hexahedron", S::Hexahedron, 20, true},
    {26, "quadratic wedge", S::Wedge, 15, true},
    {27, "quadratic pyramid", S::Pyramid, 13, true},
    {28, "biquadratic quad", S::LowerDimension, 0, true},
    {29, "triquadratic hexahedron", S::Hexahedron, 27, true},
    {30, "quadratic polygon", S::LowerDimension, 0, true},
    {31, "triquadratic pyramid", S::Pyramid, 19, true},
    {32, "quadratic linear wedge", S::Wedge, 12, true},
    {33, "biquadratic quadratic wedge", S::Wedge, 18, true},
    {34, "biquadratic triangle", S::LowerDimension, 0, true},
    {35, "cubic line", S::LowerDimension, 0, true},
    {36, "quadratic linear quad", S::LowerDimension, 0, true},
    {37, "biquadratic quadratic hexahedron", S::Hexahedron, 24, true},
    {42, "polyhedron", S::Unsupported, 0, false},
    {68, "Lagrange curve", S::LowerDimension, 0, true},
    {69, "Lagrange triangle", S::LowerDimension, 0, true},
    {70, "Lagrange quadrilateral", S::LowerDimension, 0, true},
    {71, "Lagrange tetrahedron", S::Tetra, 0, true},
    {72, "Lagrange hexahedron", S::Hexahedron, 0, true},
    {73, "Lagrange wedge", S::Wedge, 0, true},
    {74, "Lagrange pyramid", S::Pyramid, 0, true},
    {75, "Bezier curve", S::LowerDimension, 0, true},
    {76, "Bezier triangle", S::LowerDimension, 0, true},
    {77, "Bezier quadrilateral", S::LowerDimension, 0, true},
    {78, "Bezier tetrahedron", S::Tetra, 0, true},
    {79, "Bezier hexahedron", S::Hexahedron, 0, true},
    {80, "Bezier wedge", S::Wedge, 0, true},
    {81, "Bezier pyramid", S::Pyramid, 0, true},
};

constexpr int kMaxCode = 81;

}  // namespace

const VtkCellType* find_vtk_cell_type(int64_t code) {
  // Indexed by code: loaders look every cell's type up.
  static const auto* const kByCode = [] {
    static const VtkCellType* table[kMaxCode + 1] = {};
    for (const auto& t : kCellTypes) table[t.code] = &t;
    return table;
  }();
  return code >= 0 && code <= kMaxCode ? kByCode[code] : nullptr;
}

int corner_count(CellShape shape) {
  switch (shape) {
    case S::Tetra:
      return 4;
    case S::Hexahedron:
    case S::Voxel:
      return 8;
    case S::Wedge:
      return 6;
    case S::Pyramid:
      return 5;
    default:
      return 0;
  }
}

size_t CellSplitter::tets_of(CellShape shape) {
  switch (shape) {
    case S::Tetra:
      return 1;
    case S::Hexahedron:
    case S::Voxel:
      return 6;
    case S::Wedge:
      return 3;
    case S::Pyramid:
      return 2;
    default:
      return 0;
  }
}

void CellSplitter::add_tet(std::array<int32_t, 4> t, int64_t record, int64_t cell) {
  // Oriented here, as add_hexahedron does, so that a split never counts as
  // an input reorientation (the ids are in range: add() is told so).
  const float* x = raw_.xyz.data();
  if (tet_volume6(x + 3 * size_t(t[0]), x + 3 * size_t(t[1]), x + 3 * size_t(t[2]),
                  x + 3 * size_t(t[3])) < 0)
    std::swap(t[2], t[3]);
  raw_.tets.insert(raw_.tets.end(), t.begin(), t.end());
  if (record >= 0) raw_.tet_record.push_back(record);
  tet_cell_.push_back(cell);
}

std::string CellSplitter::add(const VtkCellType& t, const int32_t* v, size_t count, int64_t cell,
                              int64_t record) {
  if (t.shape == S::LowerDimension) {
    ++skipped_;
    return "";
  }
  if (t.shape == S::Unsupported)
    return std::string("VTK type ") + std::to_string(t.code) + " (" + t.name +
           ") is not read: pray reads tetrahedra, hexahedra, voxels, wedges and pyramids "
           "(and their quadratic forms)";
  const auto corners = size_t(corner_count(t.shape));
  if (t.nodes > 0 ? count != size_t(t.nodes) : count < corners)
    return std::string("a ") + t.name + " needs " + (t.nodes > 0 ? "" : "at least ") +
           std::to_string(t.nodes > 0 ? size_t(t.nodes) : corners) + " vertices, this one has " +
           std::to_string(count);
  if (t.curved) ++curved_;
  switch (t.shape) {
    case S::Tetra:
      // Input tetrahedra keep their orientation: build_mesh counts the flips.
      raw_.tets.insert(raw_.tets.end(), v, v + 4);
      if (record >= 0) raw_.tet_record.push_back(record);
      tet_cell_.push_back(cell);
      break;
    case S::Hexahedron:
    case S::Voxel: {
      // A voxel is a hexahedron with its vertices in lexicographic order.
      const std::array<int32_t, 8> h =
          t.shape == S::Voxel
              ? std::array<int32_t, 8>{v[0], v[1], v[3], v[2], v[4], v[5], v[7], v[6]}
              : std::array<int32_t, 8>{v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]};
      const size_t before = raw_.tet_count();
      raw_.add_hexahedron(h, record);
      tet_cell_.resize(tet_cell_.size() + raw_.tet_count() - before, cell);
      break;
    }
    case S::Pyramid: {
      // Base 0-1-2-3, apex 4: the base's diagonal through its smallest id.
      int m = 0;
      for (int i = 1; i < 4; ++i)
        if (v[i] < v[m]) m = i;
      if (m % 2 == 0) {
        add_tet({v[0], v[1], v[2], v[4]}, record, cell);
        add_tet({v[0], v[2], v[3], v[4]}, record, cell);
      } else {
        add_tet({v[1], v[2], v[3], v[4]}, record, cell);
        add_tet({v[1], v[3], v[0], v[4]}, record, cell);
      }
      break;
    }
    case S::Wedge: {
      // Triangles 0-1-2 and 3-4-5.  Renumber so that the smallest id is
      // local 0 (rotating the triangles, swapping them if it is on top);
      // the quadrilaterals through it are cut through it, the third one
      // along its diagonal through its smallest id (convert.py's rule).
      int m = 0;
      for (int i = 1; i < 6; ++i)
        if (v[i] < v[m]) m = i;
      const int q = m % 3;
      const int lo[3] = {q, (q + 1) % 3, (q + 2) % 3};
      int32_t w[6];
      for (int i = 0; i < 3; ++i) {
        w[m < 3 ? i : i + 3] = v[lo[i]];
        w[m < 3 ? i + 3 : i] = v[lo[i] + 3];
      }
      add_tet({w[0], w[4], w[5], w[3]}, record, cell);
      if (std::min(w[1], w[5]) < std::min(w[2], w[4])) {
        add_tet({w[0], w[1], w[2], w[5]}, record, cell);
        add_tet({w[0], w[1], w[5], w[4]}, record, cell);
      } else {
        add_tet({w[0], w[1], w[2], w[4]}, record, cell);
        add_tet({w[0], w[2], w[5], w[4]}, record, cell);
      }
      break;
    }
    default:
      break;
  }
  return "";
}

void CellSplitter::warn(const std::string& path) const {
  if (skipped_ > 0)
    log_warning(path + ": skipped " + std::to_string(skipped_) +
                (skipped_ == 1 ? " cell" : " cells") +
                " of lower dimension (vertices, lines or polygons)");
  if (curved_ > 0)
    log_warning(
        path + ": " + std::to_string(curved_) +
        (curved_ == 1 ? " quadratic or higher-order cell" : " quadratic or higher-order cells") +
        " rendered linear: only the corners are kept");
}

std::vector<float> cell_to_point(const RawMesh& raw, const std::vector<int64_t>& tet_cell,
                                 const std::vector<float>& cell_values) {
  const size_t nv = raw.vertex_count();
  std::vector<double> sum(nv, 0.0);
  std::vector<uint32_t> count(nv, 0);
  int32_t corners[8];
  for (size_t t = 0; t < tet_cell.size();) {
    // The run of tetrahedra of one cell, and the distinct corners they use.
    const int64_t cell = tet_cell[t];
    size_t n = 0;
    for (; t < tet_cell.size() && tet_cell[t] == cell; ++t)
      for (int k = 0; k < 4; ++k) {
        const int32_t id = raw.tets[4 * t + size_t(k)];
        if (std::find(corners, corners + n, id) == corners + n && n < 8) corners[n++] = id;
      }
    const double value = cell_values[size_t(cell)];
    for (size_t k = 0; k < n; ++k) {
      sum[size_t(corners[k])] += value;
      ++count[size_t(corners[k])];
    }
  }
  std::vector<float> out(nv, 0.0f);
  for (size_t i = 0; i < nv; ++i)
    if (count[i] > 0) out[i] = float(sum[i] / count[i]);
  return out;
}

void set_field(RawMesh& raw, FieldChoice::Result field, const std::vector<int64_t>& tet_cell,
               const FieldRequest& request) {
  if (!field.note.empty() && !request.quiet) log_warning(field.note);
  if (!field.found) return;
  raw.field = field.label;
  if (field.association == Association::Point) {
    raw.scalar = std::move(field.values);
  } else if (request.cell_to_point) {
    raw.scalar = cell_to_point(raw, tet_cell, field.values);
  } else {
    raw.cell_scalar.resize(tet_cell.size());
    for (size_t t = 0; t < tet_cell.size(); ++t)
      raw.cell_scalar[t] = field.values[size_t(tet_cell[t])];
  }
}

}  // namespace pray
