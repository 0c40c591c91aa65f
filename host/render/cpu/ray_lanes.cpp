// host/render/cpu/ray_lanes.cpp — the lanes of ray_lanes.h: kernels/shared/
// lanes.h compiled once per x86/ARM target by Highway (foreach_target.h
// re-includes this file) and dispatched at run time.  The vector types are
// GCC's vector extensions of the target's width (kernels/shared/vector.h:
// 16 lanes on AVX-512, 8 on AVX2, its gathers, FMA and mask tests as their
// intrinsics), two vectors side by side.  Only targets with a native FMA
// compile the lanes: an FMA must be one rounding, as kernels/shared's
// PRAY_FMA is.
#ifndef PRAY_WITH_HWY
// Built without Highway: no lanes, the cpu backend walks one ray at a time.
#include "render/cpu/ray_lanes.h"
namespace pray {
bool ray_lanes_cover(int integrator, int traversal) {
  return traversal == PRAY_TRAVERSAL_WATERTIGHT &&
         (integrator == PRAY_INTEGRATOR_AUTO || integrator == PRAY_INTEGRATOR_CONSTANT);
}
std::string ray_lanes_target() {
  return "";
}
int ray_lanes_width() {
  return 0;
}
void trace_ray_lanes(const LaneFrame&, const LaneRay*, int, RayResult<float>*) {}
}  // namespace pray
#else
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/cpu/ray_lanes.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "render/cpu/ray_lanes.h"

#ifndef PRAY_RAY_LANES_ONCE
#define PRAY_RAY_LANES_ONCE
#include <cstring>
#if HWY_ARCH_X86
#include <immintrin.h>
#endif
#endif  // PRAY_RAY_LANES_ONCE

HWY_BEFORE_NAMESPACE();
namespace pray {
namespace HWY_NAMESPACE {

#if HWY_NATIVE_FMA && HWY_TARGET != HWY_SCALAR && HWY_TARGET != HWY_EMU128 && HWY_MAX_BYTES <= 64
using namespace km;  // NOLINT(google-build-using-namespace): lanes.h calls the _f functions

// kernels/shared/vector.h's width and operations for this target.
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
#define PRAY_LANE_WIDTH 16
#define PRAY_VECTOR_AVX512 1
#elif HWY_ARCH_X86 && HWY_TARGET == HWY_AVX2
#define PRAY_LANE_WIDTH 8
#define PRAY_VECTOR_AVX2 1
#else
#define PRAY_LANE_WIDTH 4
#endif
#ifndef PRAY_LANE_GROUPS_CPU
#define PRAY_LANE_GROUPS_CPU 2  // vectors walked side by side
#endif
#define PRAY_LANE_GROUPS PRAY_LANE_GROUPS_CPU
// GCC 12 takes the AVX-512 intrinsics' deliberately undefined inputs
// (_mm512_undefined_*) for uninitialised values where AVX-512 comes from
// Highway's target pragma rather than -march.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
/* clang-format off */
#include "shared/vector.h"
#include "shared/lanes.h"
/* clang-format on */

// The lanes' ray source (lanes.h): the list in its order.
struct PrayLaneSource {
  const LaneRay* rays;
  int n, next;
  RayResult<float>* out;
};

inline int pray_lane_next(PrayLaneSource* src, const int** entries, int* count, float* px,
                          float* py) {
  if (src->next >= src->n) return -1;
  const LaneRay& ray = src->rays[src->next];
  *entries = ray.entries;
  *count = ray.count;
  *px = ray.px;
  *py = ray.py;
  return src->next++;
}

inline void pray_lane_done(PrayLaneSource* src, const PrayLanes* st, int l) {
  RayResult<float>& r = src->out[st->ray[l]];
  r.r = st->ar[l], r.g = st->ag[l], r.b = st->ab[l], r.a = 1.0f - st->at[l];
  r.path = st->path[l];
  r.last_entry = pray_lane_last_entry(st, l);
  r.path_before_last = st->path_before[l];
  r.steps = st->steps[l];
  r.status = unsigned(st->status[l]);
  r.cheap_pieces = st->cheap[l];
  r.exact_pieces = st->exact[l];
  r.error_bound = st->err[l];
}

HWY_NOINLINE void TraceLanes(const LaneFrame& frame, const LaneRay* rays, int n,
                             RayResult<float>* out) {
  const PrayLaneFrame f = pray_lane_frame(frame.tets, frame.sv, frame.tf, &frame.params);
  PrayLaneSource src{rays, n, 0, out};
  PrayLanes st;
  pray_lanes_run(&st, &f, &src);
}

HWY_NOINLINE int LaneCount() {
  return PRAY_LANES;
}

#pragma GCC diagnostic pop
#undef PRAY_LANES
#undef PRAY_LANE_GROUPS
#undef PRAY_LANE_WIDTH
#undef PRAY_VECTOR_AVX512
#undef PRAY_VECTOR_AVX2
#else
HWY_NOINLINE void TraceLanes(const LaneFrame&, const LaneRay*, int, RayResult<float>*) {}
HWY_NOINLINE int LaneCount() {
  return 0;
}
#endif

}  // namespace HWY_NAMESPACE
}  // namespace pray
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "util/log.h"

namespace pray {
HWY_EXPORT(TraceLanes);
HWY_EXPORT(LaneCount);

namespace {
// PRAY_CPU_LANES: "0" switches the lanes off; "avx2" keeps them to AVX2 on
// an AVX-512 machine (the other CPU kind's code, timed on this one).
bool lanes_switched_off() {
  const char* v = std::getenv("PRAY_CPU_LANES");
  if (v != nullptr && std::strcmp(v, "avx2") == 0) {
    static const bool once = [] {
      // A -march=native build on an AVX-512 CPU compiles no AVX2 code:
      // disabling the better targets would leave none.
      if ((HWY_TARGETS & HWY_AVX2) == 0) {
        log_warning(
            "PRAY_CPU_LANES=avx2: this build has no AVX2 code (-march=native on an "
            "AVX-512 CPU; configure with -DPRAY_NATIVE=OFF); the lanes run as built");
        return false;
      }
      hwy::DisableTargets(HWY_AVX3 | HWY_AVX3_DL);
      return true;
    }();
    (void)once;
  }
  return v != nullptr && std::strcmp(v, "0") == 0;
}
}  // namespace

bool ray_lanes_cover(int integrator, int traversal) {
  return traversal == PRAY_TRAVERSAL_WATERTIGHT &&
         (integrator == PRAY_INTEGRATOR_AUTO || integrator == PRAY_INTEGRATOR_CONSTANT);
}

int ray_lanes_width() {
  if (lanes_switched_off()) return 0;
  return HWY_DYNAMIC_DISPATCH(LaneCount)();
}

std::string ray_lanes_target() {
  if (ray_lanes_width() == 0) return "";
  // the target the dispatch picks: the best one this CPU supports
  const int64_t targets = hwy::SupportedTargets() & HWY_TARGETS;
  return hwy::TargetName(targets & -targets);
}

void trace_ray_lanes(const LaneFrame& frame, const LaneRay* rays, int n, RayResult<float>* out) {
  lanes_switched_off();  // applies PRAY_CPU_LANES=avx2 before the first dispatch
  static const bool blocks = [] {
    const char* v = std::getenv("PRAY_LANE_BLOCKS");
    return !(v && std::strcmp(v, "0") == 0);
  }();
  if (!blocks || n < 64) {
    HWY_DYNAMIC_DISPATCH(TraceLanes)(frame, rays, n, out);
    return;
  }
  // The rays in blocks of 8 x 4 pixels (a stable counting sort by block), so
  // that the lanes walking at one time cover a compact patch of the screen
  // and read the same tetrahedra, not a strip of one row.
  int c0 = int(rays[0].px), c1 = c0, r0 = int(rays[0].py), r1 = r0;
  for (int i = 1; i < n; ++i) {
    const int c = int(rays[i].px), r = int(rays[i].py);
    c0 = std::min(c0, c), c1 = std::max(c1, c), r0 = std::min(r0, r), r1 = std::max(r1, r);
  }
  const int nbx = ((c1 - c0) >> 3) + 1, nblocks = nbx * (((r1 - r0) >> 2) + 1);
  thread_local std::vector<int> start, order;
  thread_local std::vector<LaneRay> sorted;
  thread_local std::vector<RayResult<float> > results;
  start.assign(size_t(nblocks) + 1, 0);
  auto block = [&](const LaneRay& ray) {
    return ((int(ray.py) - r0) >> 2) * nbx + ((int(ray.px) - c0) >> 3);
  };
  for (int i = 0; i < n; ++i) ++start[size_t(block(rays[i])) + 1];
  for (int b = 0; b < nblocks; ++b) start[size_t(b) + 1] += start[size_t(b)];
  order.resize(size_t(n));
  sorted.resize(size_t(n));
  for (int i = 0; i < n; ++i) {
    const int at = start[size_t(block(rays[i]))]++;
    order[size_t(at)] = i;
    sorted[size_t(at)] = rays[i];
  }
  results.resize(size_t(n));
  HWY_DYNAMIC_DISPATCH(TraceLanes)(frame, sorted.data(), n, results.data());
  for (int i = 0; i < n; ++i) out[order[size_t(i)]] = results[size_t(i)];
}

}  // namespace pray
#endif  // HWY_ONCE
#endif  // PRAY_WITH_HWY
