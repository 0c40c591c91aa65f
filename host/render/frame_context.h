// host/render/frame_context.h — the part of a FrameContext that every frame
// of a run shares, built once.
// Owns: FrameSettings (how to integrate, walk and project) and the one
// function that turns them, a mesh and a transfer function into a context:
// the packed transfer function with its density, the preintegration table
// when that integrator is asked for.  Camera and quadtree are set per frame.
#pragma once

#include <optional>

#include "optics/transfer_function.h"
#include "render/frame.h"

namespace pray {

struct FrameSettings {
  double density = 1.0;
  IntegratorConfig integrator;
  int traversal = PRAY_TRAVERSAL_WATERTIGHT;
  Precision precision = Precision::Float;
  ProjectionScheme projection = ProjectionScheme::Tiles;
  double cutoff = 1e-4;  // early ray termination (the reference backend ignores it)
  int64_t step_cap = 0;  // 0: number of tets + 16
};

FrameContext make_frame_context(const TetMesh& mesh, const TransferFunction& tf,
                                const FrameSettings& settings);

// The sub-mesh of the tets the context's transfer function can see
// (optics/visibility.h, mesh/submesh.h), for the renderers to walk instead
// of `mesh` (--cull on): the same picture up to rounding, fewer steps.
// Built once per transfer function, not per frame.  Nothing when every tet
// is visible, or all but a few (under 5%): the renderers then walk `mesh`
// itself (no copy of it).
std::optional<TetMesh> visible_submesh(const TetMesh& mesh, const FrameContext& ctx);

// The mesh a frame with `camera` walks: `mesh` itself, or, when a
// perspective eye is inside or near it (view/camera.h near_plane), its part
// beyond the near plane (mesh/clip.h), built into `clipped`: rays then enter
// through the cut faces at the near plane (the eye inside the volume, a
// hole of it included) and the perspective map sees only vertices in front.
const TetMesh* frame_mesh(const TetMesh& mesh, const Camera& camera, TetMesh& clipped);

}  // namespace pray
