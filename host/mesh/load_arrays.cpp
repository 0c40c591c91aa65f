#include "mesh/load_arrays.h"

#include <cmath>
#include <limits>

#include "mesh/vtk_cells.h"
#include "util/error.h"
#include "util/log.h"
#include "util/text_reader.h"

namespace pray {
namespace {

// VTK's vtkGhostType bit of a cell that another piece holds too (the .vtu
// loader leaves such cells out).
constexpr unsigned kDuplicateCell = 1;

[[noreturn]] void fail(const GridArrays& g, const std::string& what) {
  throw InputError(text::printable(g.source + ": " + what));
}

void check_shape(const GridArrays& g) {
  if (g.point_count > 0 && !g.points) fail(g, "points: no values");
  if (g.point_count >= size_t(INT32_MAX)) fail(g, "too many points for 32-bit ids");
  if (!g.offsets) fail(g, "offsets: no values (a cell count + 1, from 0)");
  if (g.cell_count > 0 && !g.types) fail(g, "cell types: no values");
  if (g.offsets[0] != 0) fail(g, "offsets: must start at 0, found " + std::to_string(g.offsets[0]));
  for (size_t c = 0; c < g.cell_count; ++c)
    if (g.offsets[c + 1] < g.offsets[c])
      fail(g, "offsets: must not decrease: " + std::to_string(g.offsets[c + 1]) + " after " +
                  std::to_string(g.offsets[c]) + " (cell " + std::to_string(c) + ")");
  if (uint64_t(g.offsets[g.cell_count]) != g.connectivity_size)
    fail(g, "offsets: the last is " + std::to_string(g.offsets[g.cell_count]) +
                ", the connectivity has " + std::to_string(g.connectivity_size) + " ids");
  for (size_t i = 0; i < g.connectivity_size; ++i) {
    const std::string problem = text::index_problem(g.connectivity[i], 0, int64_t(g.point_count));
    if (!problem.empty()) fail(g, "connectivity: value " + std::to_string(i) + ": " + problem);
  }
  for (size_t c = 0; c < g.cell_count; ++c)
    if (!find_vtk_cell_type(g.types[c]))
      fail(g, "cell " + std::to_string(c) + " has unknown VTK cell type " +
                  std::to_string(g.types[c]));
  for (const GridDataArray& a : g.arrays) {
    const size_t tuples = a.association == Association::Point ? g.point_count : g.cell_count;
    if (a.tuples != tuples)
      fail(g, std::string(association_name(a.association)) + " array '" + a.name + "' has " +
                  std::to_string(a.tuples) + " tuples for " + std::to_string(tuples) +
                  (a.association == Association::Point ? " points" : " cells"));
    if (a.components < 1) fail(g, "array '" + a.name + "' has no components");
    if (a.numeric && a.tuples > 0 && !a.values) fail(g, "array '" + a.name + "': no values");
  }
}

}  // namespace

RawMesh load_grid_arrays(const GridArrays& g, const FieldRequest& request,
                         std::vector<int64_t>* tet_cell) {
  check_shape(g);
  RawMesh raw;
  raw.source = g.source;
  raw.xyz.resize(3 * g.point_count);
  for (size_t i = 0; i < raw.xyz.size(); ++i) {
    const double d = g.points[i];
    if (!(std::fabs(d) <= double(std::numeric_limits<float>::max())))
      fail(g, "points: value " + std::to_string(i) + ": " + text::float_problem(d, "coordinate"));
    raw.xyz[i] = float(d);
  }

  // The scalar's array, chosen as the .vtu loader chooses (point data first).
  FieldChoice choice(request.name);
  const GridDataArray* ghost = nullptr;
  for (const GridDataArray& a : g.arrays) {
    if (a.name == "vtkGhostType") {
      if (a.association == Association::Cell && a.components == 1 && a.numeric) ghost = &a;
      continue;
    }
    const std::string why_not = a.numeric ? "" : "not numeric";
    if (choice.offer(a.association, a.name, why_not, a.components))
      choice.keep(a.association, a.name, {});
  }
  const int component = choice.component();
  FieldChoice::Result field = choice.finish(g.source);
  if (field.found) {
    for (const GridDataArray& a : g.arrays) {
      if (a.association != field.association || a.name != field.name || !a.numeric) continue;
      // each tuple reduced as the file loaders reduce it (tuple_scalar)
      const auto n = size_t(a.components);
      field.values.resize(a.tuples);
      for (size_t i = 0; i < a.tuples; ++i) {
        const double* tuple = a.values + i * n;
        for (size_t k = 0; k < n; ++k) {
          const std::string problem = text::float_problem(tuple[k], "scalar");
          if (!problem.empty())
            fail(g, std::string(association_name(a.association)) + " array '" + a.name +
                        "': value " + std::to_string(i * n + k) + ": " + problem);
        }
        field.values[i] = float(tuple_scalar(tuple, a.components, component));
      }
      break;
    }
  }

  size_t ntets = 0;
  for (size_t c = 0; c < g.cell_count; ++c)
    ntets += CellSplitter::tets_of(find_vtk_cell_type(g.types[c])->shape);
  raw.tets.reserve(4 * ntets);
  CellSplitter split(raw);
  std::vector<int32_t> ids;
  int64_t duplicates = 0;
  for (size_t c = 0; c < g.cell_count; ++c) {
    const double flags = ghost ? ghost->values[c] : 0.0;
    if (flags >= 0 && flags < 256 && (unsigned(flags) & kDuplicateCell) != 0) {
      ++duplicates;
      continue;
    }
    ids.clear();
    for (int64_t i = g.offsets[c]; i < g.offsets[c + 1]; ++i)
      ids.push_back(int32_t(g.connectivity[i]));  // in range: checked above
    const std::string problem =
        split.add(*find_vtk_cell_type(g.types[c]), ids.data(), ids.size(), int64_t(c), -1);
    if (!problem.empty()) fail(g, "cell " + std::to_string(c) + ": " + problem);
  }
  if (!request.quiet) split.warn(g.source);
  if (duplicates > 0)
    log_info(g.source + ": left out " + std::to_string(duplicates) +
             " ghost cells (vtkGhostType: copies of another piece's cells)");
  set_field(raw, std::move(field), split.tet_cell(), request);
  if (tet_cell) *tet_cell = split.tet_cell();
  return raw;
}

}  // namespace pray
