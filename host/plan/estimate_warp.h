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

#include <vector>

#include "view/camera.h"

namespace pray {

// cost[i], depth[i] (entry depth of pixel i's ray; NaN where unknown: then
// the ray is taken to be centred on the depth of the camera's centre, as a
// chord of a sphere about it is) and path[i] (its world length inside the
// mesh) of a from.width x from.height frame; `out` gets to.width x
// to.height costs.
void warp_costs(const std::vector<double>& cost, const float* depth, const float* path,
                const Camera& from, const Camera& to, int sub_points, std::vector<double>& out);

}  // namespace pray
