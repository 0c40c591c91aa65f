// host/plan/estimate_warp.h — the last frame's costs moved to where the
// camera's motion takes them (section 4.1.1's frame-to-frame coherence,
// followed through the motion instead of kept in place), cell by cell.
// Owns: the forward warp of a frame's cells (plan/cell_frame.h) from one
// camera to another's grid.  A cell's rays that ran to their end move as
// mass: their cost spread over `sub_points` points along their mean path
// (split between the first and the last span for rays that left the mesh
// and came back), each carried to the new screen and splatted bilinearly
// onto the four nearest cells; the total is kept (up to what leaves the
// screen), and a rotation's shear of near against far matter is modelled to
// first order.  Rays the opacity cut-off stopped move as a value, a cost per
// ray, from their walked path's middle (docs/algorithms.md).
#pragma once

#include <vector>

#include "plan/cell_frame.h"
#include "screen/visibility.h"
#include "view/camera.h"

namespace pray {

// The estimated cost of each cell of `to_grid` (the grid of camera `to`)
// from `last` (a frame seen by its camera).  With `visible`
// (screen/visibility.h from last's camera to `to`): a cell no ray will
// enter costs nothing (the splat's fringe past a silhouette), stopped rays
// cost their value for each pixel the new camera covers, and a cell that
// only faces the last frame did not see cover (no warped ray landed there)
// takes its nearest neighbour's value along its row, else its column, less
// where its rays have less to walk.  Spread over threads (bands of cell
// rows); the result depends on the grids alone.
void warp_cells(const CellFrame& last, const Camera& to, const CellGrid& to_grid, int sub_points,
                const CellVisibility* visible, std::vector<double>& out);

}  // namespace pray
