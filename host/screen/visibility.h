// host/screen/visibility.h — what a camera will see of the mesh, cell by
// cell, before the frame renders: which pixels' rays will enter the mesh and
// which of them enter by a face the last frame's camera saw edge-on or from
// behind (what the motion brings into view, which no ray of the last frame
// crossed), with the length such a ray walks before it first leaves.
// Owns: the facing test of every boundary face under two cameras and the
// facing faces' coverage at a few sample points a cell (kSamplesPerCellSide),
// so that the planner's estimate (plan/estimate_warp.h) knows those cells
// before they render, at a cost that grows with cells, not pixels.
#pragma once

#include <vector>

#include "mesh/mesh.h"
#include "tiling/cell_grid.h"
#include "view/camera.h"

namespace pray {

// Per cell of `grid` (row-major), in pixels of the cell (samples scaled by
// the pixels each stands for).
struct CellVisibility {
  CellGrid grid;
  std::vector<float> covered;     // pixels whose rays will enter the mesh
  std::vector<float> newly_seen;  // of those, entering by a face `last` did not see
  // the mean world length the newly seen rays will walk before they first
  // leave the mesh (from the nearest face facing the eye to the nearest face
  // turned away behind it), NaN where none is newly seen
  std::vector<float> fresh_path;
  std::vector<float> pixels;  // the cell's pixels (narrower at the image's edge)
};

// Sample points a cell side: min(side / 2, this), at least 1, evenly spread,
// at pixel centres.
constexpr int kSamplesPerCellSide = 4;

// `camera`'s cells under `grid`; `last` the camera of the frame the estimate
// comes from.  Spread over `threads` threads (bands of sample rows).
void visible_cells(const TetMesh& mesh, const Camera& last, const Camera& camera,
                   const CellGrid& grid, CellVisibility& out, int threads = 1);

}  // namespace pray
