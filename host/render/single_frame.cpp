#include "render/single_frame.h"

#include "optics/preintegration.h"
#include "schedule/schedule.h"
#include "tiling/regular.h"

namespace pray {

FrameResult render_frame(Backend& backend, const TetMesh& mesh, const FrameSpec& spec) {
  const TransferFunction tf = load_transfer_function(spec.tf);
  FrameContext ctx;
  ctx.mesh = &mesh;
  ctx.camera = fit_camera(mesh, spec.angles, spec.width, spec.height);
  ctx.tf = tf.packed(spec.density);
  ctx.tf_points = tf.size();
  ctx.integrator = spec.integrator;
  ctx.traversal = spec.traversal;
  if (spec.integrator.kind == PRAY_INTEGRATOR_PREINTEGRATED)
    ctx.preintegration = build_preintegration_table(ctx.tf, spec.integrator.table_size,
                                                    characteristic_segment_length(mesh));
  ctx.precision = spec.precision;
  ctx.projection = spec.projection;
  ctx.cutoff = backend.name() == "reference" ? 0.0 : spec.cutoff;
  const auto tiles = regular_tiles(spec.width, spec.height, spec.tiles);
  std::vector<double> costs;
  for (const auto& t : tiles) costs.push_back(double(t.pixels()));
  const auto assignment = assign_makespan(costs, backend.device_count());
  FrameResult r;
  r.buffers.resize(spec.width, spec.height);
  backend.render(ctx, tiles, assignment, r.buffers, r.counters);
  return r;
}

}  // namespace pray
