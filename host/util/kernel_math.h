// host/util/kernel_math.h — the kernels' shared maths (kernels/shared),
// compiled as C++ in both precisions: pray_trace_ray_f / pray_trace_ray_d, ...
// This is the only place the host includes kernels/shared/math.h; the cpu and
// reference backends call these very functions so that they cannot drift from
// the OpenCL kernels.
#pragma once

#include <cmath>

#include "shared/types.h"

namespace pray::km {

#define PRAY_REAL float
#define PRAY_FN(name) name##_f
#include "shared/math.h"
#undef PRAY_FN
#undef PRAY_REAL

#define PRAY_REAL double
#define PRAY_FN(name) name##_d
#include "shared/math.h"
#undef PRAY_FN
#undef PRAY_REAL

}  // namespace pray::km

namespace pray {

// The shared functions by precision, for code templated on the real type.
template <class Real>
struct KernelMath;

template <>
struct KernelMath<float> {
  using Ray = km::PrayRay_f;
  using Accum = km::PrayAccum_f;
  static constexpr auto enter = &km::pray_ray_enter_f;
  static constexpr auto face_screen = &km::pray_face_screen_f;
  static constexpr auto row_span = &km::pray_face_row_span_f;
  static constexpr auto step = &km::pray_ray_step_f;
  static constexpr auto trace = &km::pray_trace_ray_f;
  static constexpr auto accum_init = &km::pray_accum_init_f;
  static constexpr auto integrate = &km::pray_integrate_segment_f;
  static constexpr auto tf_eval = &km::pray_tf_eval_f;
  using Optics = km::PrayOptics_f;
  using Lens = km::PrayLens_f;
  using Params = PrayTraverseParams_f;
  static constexpr auto params_optics = &km::pray_params_optics_f;
  static constexpr auto params_lens = &km::pray_params_lens_f;
  static constexpr auto lens_ray_scale = &km::pray_lens_ray_scale_f;
  static constexpr auto lens_segment = &km::pray_lens_segment_f;
};

template <>
struct KernelMath<double> {
  using Ray = km::PrayRay_d;
  using Accum = km::PrayAccum_d;
  static constexpr auto enter = &km::pray_ray_enter_d;
  static constexpr auto face_screen = &km::pray_face_screen_d;
  static constexpr auto row_span = &km::pray_face_row_span_d;
  static constexpr auto step = &km::pray_ray_step_d;
  static constexpr auto trace = &km::pray_trace_ray_d;
  static constexpr auto accum_init = &km::pray_accum_init_d;
  static constexpr auto integrate = &km::pray_integrate_segment_d;
  static constexpr auto tf_eval = &km::pray_tf_eval_d;
  using Optics = km::PrayOptics_d;
  using Lens = km::PrayLens_d;
  using Params = PrayTraverseParams_d;
  static constexpr auto params_optics = &km::pray_params_optics_d;
  static constexpr auto params_lens = &km::pray_params_lens_d;
  static constexpr auto lens_ray_scale = &km::pray_lens_ray_scale_d;
  static constexpr auto lens_segment = &km::pray_lens_segment_d;
};

}  // namespace pray
