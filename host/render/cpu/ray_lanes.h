// host/render/cpu/ray_lanes.h — the cpu backend's vector path: several rays
// walked in the SIMD lanes of one thread, chosen at run time for the widest
// instruction set of this CPU that has a fused multiply-add (Highway's
// dynamic dispatch).  Owns: the lanes' ray list (the order of its rays) and
// the dispatch.  The lanes themselves are kernels/shared/lanes.h, the source
// of the OpenCL kernel pray_traverse_lanes too, compiled here as C++ with
// GCC's vector extensions; images, steps and counters are bitwise those of
// pray_trace_ray (tests/unit/ray_lanes_test.cpp).
#pragma once

#include <cstdint>
#include <string>

#include "render/tile_worker.h"
#include "util/kernel_math.h"

namespace pray {

// One ray of a batch: its sorted entry faces and its pixel centre.
using LaneRay = RayTask<float>;

// What the frame asks of the walk; the lanes cover float, the watertight
// test and the constant or auto integrator (the rest: pray_trace_ray).
struct LaneFrame {
  const PrayTet* tets = nullptr;
  const float* sv = nullptr;
  const float* tf = nullptr;      // the transfer function (kernels/shared/tf.h)
  PrayTraverseParams_f params{};  // traverse_params (render/traverse_params.h)
};

// Whether the lanes cover a frame with this integrator and traversal.
bool ray_lanes_cover(int integrator, int traversal);

// The instruction set the lanes run on this CPU ("AVX2", "AVX3", ...) and
// their count, or "" and 0 where this CPU has no vector target with a fused
// multiply-add (then trace_ray_lanes is never to be called).  PRAY_CPU_LANES=0
// in the environment turns the path off, PRAY_CPU_LANES=avx2 keeps it to AVX2
// on an AVX-512 CPU (side-by-side timing).
std::string ray_lanes_target();
int ray_lanes_width();

// Walks rays[0 .. n) and writes out[i] for each, as pray_trace_ray would.
void trace_ray_lanes(const LaneFrame& frame, const LaneRay* rays, int n, RayResult<float>* out);

}  // namespace pray
