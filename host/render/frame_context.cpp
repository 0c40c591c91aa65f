#include "render/frame_context.h"

#include "mesh/clip.h"
#include "mesh/submesh.h"
#include "optics/preintegration.h"
#include "optics/visibility.h"

namespace pray {

FrameContext make_frame_context(const TetMesh& mesh, const TransferFunction& tf,
                                const FrameSettings& s) {
  FrameContext ctx;
  ctx.mesh = &mesh;
  ctx.tf = tf.packed(s.density);
  ctx.tf_points = tf.size();
  ctx.integrator = s.integrator;
  ctx.traversal = s.traversal;
  if (s.integrator.kind == PRAY_INTEGRATOR_PREINTEGRATED)
    ctx.preintegration = build_preintegration_table(ctx.tf, s.integrator.table_size,
                                                    characteristic_segment_length(mesh));
  ctx.precision = s.precision;
  ctx.projection = s.projection;
  ctx.cutoff = s.cutoff;
  ctx.step_cap = s.step_cap;
  return ctx;
}

std::optional<TetMesh> visible_submesh(const TetMesh& mesh, const FrameContext& ctx) {
  const int table =
      ctx.integrator.kind == PRAY_INTEGRATOR_PREINTEGRATED ? ctx.integrator.table_size : 0;
  const TetBits keep = visible_tets(mesh, ctx.tf, ctx.tf_points, visibility_margin(table));
  // A sub-mesh that hides few tets saves few steps and adds boundary faces
  // and re-entries at its holes, which can cost more than the steps saved
  // (docs/benchmarks/culling/NOTES.md): under kFewHidden of them hidden the
  // renderers walk the mesh itself, the picture the same.
  constexpr double kFewHidden = 0.05;
  if (double(kept_tets(keep)) >= (1 - kFewHidden) * double(mesh.tets.size())) return std::nullopt;
  return submesh(mesh, keep);
}

const TetMesh* frame_mesh(const TetMesh& mesh, const Camera& camera, TetMesh& clipped) {
  std::array<double, 3> normal{};
  double offset = 0;
  if (!near_plane(mesh, camera, normal, offset)) return &mesh;
  clipped = clip_mesh(mesh, normal, offset);
  return &clipped;
}

}  // namespace pray
