// host/mesh/vtk_cells.h — VTK's cell types and how each becomes tetrahedra,
// for the legacy (.vtk) and XML (.vtu) loaders alike.
//
// Owns: the cell type table (codes, names, corner counts, which are read,
// skipped or refused), and the conforming splits: hexahedra and voxels
// (RawMesh::add_hexahedron), wedges into 3 and pyramids into 2 tetrahedra by
// the rule of tools/convert.py (every quadrilateral face cut along the
// diagonal through its smallest global vertex id, so neighbours agree);
// quadratic and higher-order cells keep their corners (VTK lists them
// first).  Knows nothing of file layouts.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "mesh/mesh.h"

namespace pray {

enum class CellShape { Tetra, Hexahedron, Voxel, Wedge, Pyramid, LowerDimension, Unsupported };

struct VtkCellType {
  int code;
  const char* name;
  CellShape shape;
  int nodes;    // vertices a cell of this type has (0: any number, Lagrange and Bezier cells)
  bool curved;  // quadratic or higher order: only the corners are kept
};

// The type of a VTK cell type code, or nullptr for an unknown code.
const VtkCellType* find_vtk_cell_type(int64_t code);

// The corners of a cell of this shape (0 for the shapes that are not read).
int corner_count(CellShape shape);

// Appends VTK cells to a RawMesh as tetrahedra, remembering which cell each
// tetrahedron came from (cell data) and counting what it skipped.
class CellSplitter {
 public:
  explicit CellSplitter(RawMesh& raw) : raw_(raw) {}

  // Cell `cell` of type t with vertex ids ids[0, count): "" when it was
  // added or skipped (lower dimension), else why it cannot be (a wrong
  // vertex count, a type pray does not read).  Ids must be in range.
  // `record` is the source line kept for messages (-1: none).
  std::string add(const VtkCellType& t, const int32_t* ids, size_t count, int64_t cell,
                  int64_t record);

  // The source cell of each tetrahedron, in RawMesh::tets order.
  const std::vector<int64_t>& tet_cell() const { return tet_cell_; }
  // Tetrahedra a cell of this shape becomes (an upper bound for reserving).
  static size_t tets_of(CellShape shape);

  // One warning each for the lower-dimensional cells skipped and the curved
  // cells cut down to their corners (nothing when there were none).
  void warn(const std::string& path) const;

 private:
  void add_tet(std::array<int32_t, 4> t, int64_t record, int64_t cell);

  RawMesh& raw_;
  std::vector<int64_t> tet_cell_;
  int64_t skipped_ = 0, curved_ = 0;
};

// Cell values onto points, as ParaView's Cell Data to Point Data does: each
// point gets the mean of the values of the cells it is a corner of (points
// of no volume cell get 0).  `cell_values` holds a value per source cell,
// tet_cell the cell of each tetrahedron of raw (a cell's tetrahedra are
// consecutive, and together they use every corner of it).
std::vector<float> cell_to_point(const RawMesh& raw, const std::vector<int64_t>& tet_cell,
                                 const std::vector<float>& cell_values);

// The chosen field into raw: point values as RawMesh::scalar; cell values
// as RawMesh::cell_scalar (a value per tetrahedron, its cell's), or with
// FieldRequest::cell_to_point averaged onto the points; first the choice's
// note, if any, as a warning (the file has loaded by then) unless quiet.
void set_field(RawMesh& raw, FieldChoice::Result field, const std::vector<int64_t>& tet_cell,
               const FieldRequest& request);

}  // namespace pray
