// host/render/traverse_params.h — a frame's scalar traversal arguments
// (PrayTraverseParams, kernels/shared/types.h), filled in one place for the
// cpu backend, the reference backend's lens and the OpenCL kernels (which
// take them as one argument).  The shared code turns them into the
// integrators' parameters and the lens (pray_params_optics, pray_params_lens).
#pragma once

#include "render/frame.h"
#include "util/kernel_math.h"

namespace pray {

// No padding (types.h): the kernels' OpenCL compiler lays the record out alike.
static_assert(sizeof(PrayTraverseParams_f) == 6 * sizeof(float) + 10 * sizeof(int));
static_assert(sizeof(PrayTraverseParams_d) == 6 * sizeof(double) + 10 * sizeof(int));

template <class Real>
typename KernelMath<Real>::Params traverse_params(const FrameContext& ctx) {
  typename KernelMath<Real>::Params p{};
  p.tolerance = Real(ctx.integration_budget());
  p.cutoff = Real(ctx.cutoff);
  p.lens_origin_x = Real(ctx.camera.origin_x);
  p.lens_origin_y = Real(ctx.camera.origin_y);
  p.lens_inv_focal = Real(1 / ctx.camera.scale);
  p.lens_depth_scale = Real(ctx.camera.depth_scale);
  p.tf_n = ctx.tf_points;
  p.integrator = ctx.integrator.kind;
  p.substeps = ctx.integrator.substeps;
  p.table_n = ctx.integrator.table_size;
  p.traversal = ctx.traversal;
  p.step_cap = int(ctx.effective_step_cap());
  p.perspective = ctx.camera.perspective ? 1 : 0;
  p.height = ctx.camera.height;
  return p;
}

}  // namespace pray
