// host/mesh/load_arrays.h — a mesh from arrays already in memory, laid out
// as VTK's unstructured grid (points, connectivity, offsets, cell types, and
// named point and cell data): what the Python module hands over from NumPy
// arrays, a meshio.Mesh or a pyvista/VTK grid.
//
// Owns: the checks of those arrays (sizes, offsets, ids in range, finite
// values), each failure one InputError line naming the source, the array
// and the cell or value.  Cells become tetrahedra through CellSplitter and
// the scalar is chosen by FieldChoice as the .vtu loader does (ghost cells
// that VTK marks as duplicates left out the same way), so that a grid read
// from a file and the same grid in memory give the same RawMesh.  Knows
// nothing of Python.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "mesh/field.h"
#include "mesh/mesh.h"

namespace pray {

// A named data array: `tuples` x `components` doubles, row-major.
struct GridDataArray {
  Association association = Association::Point;
  std::string name;
  int64_t components = 1;
  const double* values = nullptr;  // null when not numeric
  size_t tuples = 0;
  bool numeric = true;  // false: listed among the arrays, never the scalar (strings, ...)
};

// Views of the arrays (none is copied until the RawMesh is made).
struct GridArrays {
  std::string source;              // names the input in messages
  const double* points = nullptr;  // 3 per point
  size_t point_count = 0;
  const int64_t* connectivity = nullptr;  // the cells' point ids, one cell after another
  size_t connectivity_size = 0;
  const int64_t* offsets = nullptr;  // cell_count + 1 entries, from 0: cell c's ids are
                                     // connectivity[offsets[c], offsets[c + 1])
  const int64_t* types = nullptr;    // VTK cell type codes, one a cell
  size_t cell_count = 0;
  std::vector<GridDataArray> arrays;  // point data, then cell data, each in order
};

// The RawMesh of the grid, the scalar chosen by `field` (field.h's rules);
// `tet_cell`, when given, gets the source cell of each of its tetrahedra.
// Throws InputError.
RawMesh load_grid_arrays(const GridArrays& grid, const FieldRequest& field = {},
                         std::vector<int64_t>* tet_cell = nullptr);

}  // namespace pray
