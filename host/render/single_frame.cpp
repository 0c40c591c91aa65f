#include "render/single_frame.h"

#include "schedule/schedule.h"
#include "tiling/regular.h"

namespace pray {

FrameResult render_frame(Backend& backend, const TetMesh& mesh, const FrameSpec& spec) {
  FrameContext ctx = make_frame_context(mesh, load_transfer_function(spec.tf), spec);
  ctx.camera = spec.has_camera ? view_camera(spec.camera, spec.width, spec.height)
                               : fit_camera(mesh, spec.angles, spec.width, spec.height);
  TetMesh clipped;  // an eye inside or near the mesh: its part beyond the near plane
  ctx.mesh = frame_mesh(mesh, ctx.camera, clipped);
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
