// host/plan/estimate_warp.h — the last frame's per-pixel cost moved to where
// the camera's motion takes it (section 4.1.1's frame-to-frame coherence,
// followed through the motion instead of kept in place).
// Owns: the forward warp of a cost raster from one camera to another.  A
// ray's cost is spread along its path inside the mesh: `sub_points` points
// at depths entry - (k + 1/2) path / sub_points (split between its first
// and last span when it has two, RayPaths), each carrying an equal share of
// length, are carried to the new camera's screen and splatted bilinearly
// onto the four nearest pixel centres.  The total cost is kept (up to what
// leaves the screen); a rotation's shear of near against far matter, which
// a single depth would miss, is modelled to first order.
#pragma once

#include <cstdint>
#include <vector>

#include "view/camera.h"

namespace pray {

// What the last frame's rays walked, per pixel of a from.width x from.height
// frame.
struct RayPaths {
  // entry depth of pixel i's ray; NaN where unknown: then the ray is taken to
  // be centred on the depth of the camera's centre, as a chord of a sphere
  // about it is
  const float* entry_depth = nullptr;
  const float* path = nullptr;  // its world length inside the mesh
  // A ray that left the mesh and came back (through a hole, a bore, between
  // the legs of a part): the depth of its last entry and the length walked
  // before it.  Its cost is spread over two spans, the first from its entry
  // (every span but the last, run together) and the last from its last
  // entry.  Null, NaN or a length of 0: one span.
  const float* last_depth = nullptr;
  const float* path_before_last = nullptr;
  const uint8_t* status = nullptr;  // PRAY_RAY_* bits, or null
};

// What the new camera's geometry says of each of its pixels before it
// renders (render/projection.h's visible_pixels): a boundary face facing
// the eye covers the pixel's centre (its ray will enter the mesh), and that
// face was edge-on or turned away in the last frame.
constexpr uint8_t kPixelCovered = 1, kPixelNewlySeen = 2, kPixelEdge = 4;

// cost[i] and rays (RayPaths) of a from.width x from.height frame; `out`
// gets to.width x to.height costs.  A ray that the
// opacity cut-off stopped (PRAY_RAY_TERMINATED) costs what reaching the
// cut-off costs, not what the tets behind hold: its cost is carried from
// the middle of its walked path as a value, the mean of the stopped rays
// that land on a pixel, so that a face turning towards the eye, spread over
// more pixels, keeps its cost per ray (docs/algorithms.md).
// With `newly_seen` (to.width x to.height, render/projection.h's
// visible_pixels from `from` to `to`): a pixel no face covers costs
// nothing (a ray of the fringe that the splat reached but that will miss the
// mesh), and a pixel whose ray enters by a face that was edge-on or turned
// away in the last frame, which no warped ray crossed, takes at least the
// cost of its nearest neighbour along its row (else its column) that warped
// rays reached; with `fresh_path` (visible_pixels' too), less where its ray
// has less to walk than that neighbour's walked before the cut-off stopped
// them, in their ratio.
void warp_costs(const std::vector<double>& cost, const RayPaths& rays, const Camera& from,
                const Camera& to, int sub_points, std::vector<double>& out,
                const uint8_t* newly_seen = nullptr, const float* fresh_path = nullptr);

}  // namespace pray
