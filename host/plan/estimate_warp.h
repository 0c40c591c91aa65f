// host/plan/estimate_warp.h — the last frame's per-pixel cost moved to where
// the camera's motion takes it (section 4.1.1's frame-to-frame coherence,
// followed through the motion instead of kept in place).
// Owns: the forward warp of a cost raster from one camera to another.  A
// ray's cost is spread along its path inside the mesh: `sub_points` points
// at depths entry - (k + 1/2) path / sub_points, each carrying an equal
// share, are carried to the new camera's screen and splatted bilinearly
// onto the four nearest pixel centres.  The total cost is kept (up to what
// leaves the screen); a rotation's shear of near against far matter, which
// a single depth would miss, is modelled to first order.
#pragma once

#include <cstdint>
#include <vector>

#include "view/camera.h"

namespace pray {

// cost[i], depth[i] (entry depth of pixel i's ray; NaN where unknown: then
// the ray is taken to be centred on the depth of the camera's centre, as a
// chord of a sphere about it is), path[i] (its world length inside the
// mesh) and status[i] (PRAY_RAY_* bits, or null) of a from.width x
// from.height frame; `out` gets to.width x to.height costs.  A ray that the
// opacity cut-off stopped (PRAY_RAY_TERMINATED) costs what reaching the
// cut-off costs, not what the tets behind hold: its cost is carried from
// the middle of its walked path as a value, the mean of the stopped rays
// that land on a pixel, so that a face turning towards the eye, spread over
// more pixels, keeps its cost per ray (docs/algorithms.md).
void warp_costs(const std::vector<double>& cost, const float* depth, const float* path,
                const uint8_t* status, const Camera& from, const Camera& to, int sub_points,
                std::vector<double>& out);

}  // namespace pray
