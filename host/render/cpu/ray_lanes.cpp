// host/render/cpu/ray_lanes.cpp — the lanes of ray_lanes.h, compiled once per
// x86/ARM target by Highway (foreach_target.h re-includes this file) and
// dispatched at run time.  The step is the OpenCL kernel pray_traverse_lanes'
// phase A, written with Highway's operations instead of a loop for PoCL's
// vectoriser: every operation is one IEEE operation of the scalar code, in
// its order (an FMA only where kernels/shared writes PRAY_FMA, so only targets
// with a native FMA compile the lanes: elsewhere Highway's MulAdd would round
// twice).  Unlike the kernel, a lane whose ray is finished takes the next ray
// of the list at once, so no lane idles while the longest ray of a group
// walks on.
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
namespace pray {
namespace lanes_detail {

constexpr int kMaxLanes = 32;  // AVX3: 16 floats, two vectors side by side

// The lane state, structure of arrays: PrayRay, PrayAccum, the ray's counters
// and where it is in its entry list.
struct alignas(64) LaneState {
  int32_t tet[kMaxLanes], face[kMaxLanes], id0[kMaxLanes], id1[kMaxLanes], id2[kMaxLanes];
  float ux0[kMaxLanes], ux1[kMaxLanes], ux2[kMaxLanes], uy0[kMaxLanes], uy1[kMaxLanes],
      uy2[kMaxLanes];
  float z0[kMaxLanes], z1[kMaxLanes], z2[kMaxLanes], s0[kMaxLanes], s1[kMaxLanes], s2[kMaxLanes];
  float lam0[kMaxLanes], lam1[kMaxLanes], lam2[kMaxLanes], z_in[kMaxLanes], s_in[kMaxLanes];
  float ar[kMaxLanes], ag[kMaxLanes], ab[kMaxLanes], at[kMaxLanes], last_s[kMaxLanes];
  int32_t last_piece[kMaxLanes], has_last[kMaxLanes];
  uint32_t cheap[kMaxLanes], exact[kMaxLanes];
  float err[kMaxLanes];  // PrayAccum::err
  float px[kMaxLanes], py[kMaxLanes], path[kMaxLanes];
  float path_before[kMaxLanes];  // the path walked before the current entry
  int32_t steps[kMaxLanes], status[kMaxLanes], active[kMaxLanes];
  // phase A's verdict: redo 1 = the whole step in scalar code, 2 = only the
  // segment (committed walk); outcome 1 = exited the mesh, 2 = terminated
  int32_t redo[kMaxLanes], outcome[kMaxLanes];
  float seg_len[kMaxLanes], seg_from[kMaxLanes];
  float ray_scale[kMaxLanes];  // perspective: pray_lens_ray_scale of the lane's pixel
  // the tet and entry face before the vector step (it commits them before
  // it knows whether the segment is finite: phase B restores them for redo 1)
  int32_t prev_tet[kMaxLanes], prev_face[kMaxLanes];
  // not read by the vector step
  int32_t ray[kMaxLanes], entry[kMaxLanes];
};

using Km = KernelMath<float>;

inline void lane_from_ray(LaneState& st, int l, const km::PrayRay_f& r) {
  st.tet[l] = r.tet, st.face[l] = r.face;
  st.id0[l] = r.id[0], st.id1[l] = r.id[1], st.id2[l] = r.id[2];
  st.ux0[l] = r.ux[0], st.ux1[l] = r.ux[1], st.ux2[l] = r.ux[2];
  st.uy0[l] = r.uy[0], st.uy1[l] = r.uy[1], st.uy2[l] = r.uy[2];
  st.z0[l] = r.z[0], st.z1[l] = r.z[1], st.z2[l] = r.z[2];
  st.s0[l] = r.s[0], st.s1[l] = r.s[1], st.s2[l] = r.s[2];
  st.lam0[l] = r.lam[0], st.lam1[l] = r.lam[1], st.lam2[l] = r.lam[2];
  st.z_in[l] = r.z_in, st.s_in[l] = r.s_in;
}

inline km::PrayRay_f ray_from_lane(const LaneState& st, int l) {
  km::PrayRay_f r;
  r.tet = st.tet[l], r.face = st.face[l];
  r.id[0] = st.id0[l], r.id[1] = st.id1[l], r.id[2] = st.id2[l];
  r.ux[0] = st.ux0[l], r.ux[1] = st.ux1[l], r.ux[2] = st.ux2[l];
  r.uy[0] = st.uy0[l], r.uy[1] = st.uy1[l], r.uy[2] = st.uy2[l];
  r.z[0] = st.z0[l], r.z[1] = st.z1[l], r.z[2] = st.z2[l];
  r.s[0] = st.s0[l], r.s[1] = st.s1[l], r.s[2] = st.s2[l];
  r.lam[0] = st.lam0[l], r.lam[1] = st.lam1[l], r.lam[2] = st.lam2[l];
  r.z_in = st.z_in[l], r.s_in = st.s_in[l];
  return r;
}

// Lane l enters at entry e of its ray (PRAY_LANE_ENTER of the kernel: the
// entry scalar's piece becomes the hint).
inline void lane_enter(LaneState& st, int l, const LaneFrame& f, const LaneRay& ray) {
  km::PrayRay_f r;
  km::pray_ray_enter_f(&r, f.tets, f.sv, ray.entries[st.entry[l]], st.px[l], st.py[l]);
  lane_from_ray(st, l, r);
  // perspective: the entry point carries s w (lens.h); the hint is of s
  const float s_in = f.lens.perspective ? r.s_in / r.z_in : r.s_in;
  st.last_piece[l] = km::pray_tf_piece_from_f(f.optics->tf, f.optics->tf_n, s_in, st.last_piece[l]);
}

// Lane l starts ray i of the list (the kernel's set-up for one pixel).
inline void lane_start(LaneState& st, int l, const LaneFrame& f, const LaneRay* rays, int i) {
  st.ray[l] = i;
  st.entry[l] = 0;
  st.steps[l] = 0;
  st.status[l] = PRAY_RAY_ENTERED;
  st.path[l] = st.path_before[l] = 0;
  st.ar[l] = st.ag[l] = st.ab[l] = 0;
  st.at[l] = 1;
  st.last_s[l] = 0;
  st.last_piece[l] = -1;
  st.has_last[l] = 0;
  st.cheap[l] = st.exact[l] = 0;
  st.err[l] = 0;
  st.redo[l] = st.outcome[l] = 0;
  st.seg_len[l] = st.seg_from[l] = 0;
  st.px[l] = rays[i].px;
  st.py[l] = rays[i].py;
  st.ray_scale[l] =
      f.lens.perspective ? km::pray_lens_ray_scale_f(&f.lens, st.px[l], st.py[l]) : 1.0f;
  st.active[l] = 1;
  lane_enter(st, l, f, rays[i]);
}

// A lane with nothing to walk: every field a harmless value for the vector
// step (tet 0 is read, nothing is committed).
inline void lane_idle(LaneState& st, int l) {
  st.active[l] = 0;
  st.tet[l] = st.face[l] = st.id0[l] = st.id1[l] = st.id2[l] = 0;
  st.ux0[l] = st.ux1[l] = st.ux2[l] = st.uy0[l] = st.uy1[l] = st.uy2[l] = 0;
  st.z0[l] = st.z1[l] = st.z2[l] = st.s0[l] = st.s1[l] = st.s2[l] = 0;
  st.lam0[l] = st.lam1[l] = st.lam2[l] = st.z_in[l] = st.s_in[l] = 0;
  st.ar[l] = st.ag[l] = st.ab[l] = 0;
  st.at[l] = 1;
  st.last_s[l] = 0;
  st.last_piece[l] = -1;
  st.has_last[l] = 0;
  st.err[l] = 0;
  st.px[l] = st.py[l] = st.path[l] = st.path_before[l] = 0;
  st.ray_scale[l] = 1;
  st.steps[l] = st.status[l] = 0;
  st.redo[l] = st.outcome[l] = 0;
  st.seg_len[l] = st.seg_from[l] = 0;
  st.ray[l] = -1;
}

inline void lane_finish(const LaneState& st, int l, const LaneRay& ray, RayResult<float>* out) {
  RayResult<float>& r = out[st.ray[l]];
  r.r = st.ar[l], r.g = st.ag[l], r.b = st.ab[l], r.a = 1.0f - st.at[l];
  r.path = st.path[l];
  r.last_entry = std::min(st.entry[l], ray.count - 1);  // past the list once it left for good
  r.path_before_last = st.path_before[l];
  r.steps = st.steps[l];
  r.status = unsigned(st.status[l]);
  r.cheap_pieces = st.cheap[l];
  r.exact_pieces = st.exact[l];
  r.error_bound = st.err[l];
}

// Phase B for lane l (the kernel's, one lane): the step or segment that the
// vector step left, the next entry, the end of the ray.  Returns whether the
// ray is finished.
inline bool lane_scalar(LaneState& st, int l, const LaneFrame& f, const LaneRay& ray) {
  bool done = false, exited = st.outcome[l] == 1;
  if (st.outcome[l] == 2) {
    st.err[l] += st.at[l];  // pray_trace_ray's cut-off
    st.status[l] |= PRAY_RAY_TERMINATED;
    done = true;
  } else if (st.redo[l]) {
    // a committed walk: the segment as the vector step left it (perspective:
    // its end scalar from the committed s w and depth, lens.h)
    float len = st.seg_len[l], sa = st.seg_from[l],
          sb = f.lens.perspective ? st.s_in[l] / st.z_in[l] : st.s_in[l];
    if (st.redo[l] == 1) {
      st.tet[l] = st.prev_tet[l], st.face[l] = st.prev_face[l];
      km::PrayRay_f r = ray_from_lane(st, l);
      if (st.steps[l] >= f.step_cap) {
        st.status[l] |= PRAY_RAY_LOST;
        done = true;
      } else {
        int degenerate = 0;
        const float w0 = r.z_in;
        const int where =
            km::pray_ray_step_f(&r, f.tets, f.sv, st.px[l], st.py[l], &len, &sa, &sb, &degenerate);
        st.steps[l] += 1;
        if (degenerate) st.status[l] |= PRAY_RAY_DEGENERATE;
        if (f.lens.perspective)
          km::pray_lens_segment_f(st.ray_scale[l], w0, r.z_in, &len, &sa, &sb);
        if (!std::isfinite(len) || !std::isfinite(sb)) {
          st.status[l] |= PRAY_RAY_LOST;
          done = true;
        } else {
          st.path[l] += len;
          exited = where == PRAY_STEP_EXITED;
        }
      }
      lane_from_ray(st, l, r);
    }
    if (!done) {
      km::PrayAccum_f acc;
      acc.r = st.ar[l], acc.g = st.ag[l], acc.b = st.ab[l], acc.t = st.at[l];
      acc.last_s = st.last_s[l], acc.last_piece = st.last_piece[l], acc.has_last = st.has_last[l];
      acc.cheap_pieces = st.cheap[l], acc.exact_pieces = st.exact[l];
      acc.err = st.err[l];
      km::pray_integrate_segment_f(&acc, f.optics, len, sa, sb);
      st.ar[l] = acc.r, st.ag[l] = acc.g, st.ab[l] = acc.b, st.at[l] = acc.t;
      st.last_s[l] = acc.last_s, st.last_piece[l] = acc.last_piece, st.has_last[l] = acc.has_last;
      st.cheap[l] = acc.cheap_pieces, st.exact[l] = acc.exact_pieces;
      st.err[l] = acc.err;
      if (acc.t <= f.cutoff) {
        st.err[l] += acc.t;  // pray_trace_ray's cut-off
        st.status[l] |= PRAY_RAY_TERMINATED;
        done = true;
      }
    }
  }
  if (!done && exited) {  // the next entry face, near to far
    if (++st.entry[l] < ray.count) {
      st.path_before[l] = st.path[l];
      lane_enter(st, l, f, ray);
    } else
      done = true;
  }
  return done;
}

}  // namespace lanes_detail
}  // namespace pray
#endif  // PRAY_RAY_LANES_ONCE

HWY_BEFORE_NAMESPACE();
namespace pray {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;
using namespace lanes_detail;  // NOLINT(google-build-using-namespace)

#if HWY_NATIVE_FMA && HWY_TARGET != HWY_SCALAR && HWY_TARGET != HWY_EMU128 && HWY_MAX_BYTES <= 64
#define PRAY_LANES_HERE 1

using DF = hn::ScalableTag<float>;
using DI = hn::ScalableTag<int32_t>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;
using MF = hn::Mask<DF>;
using MI = hn::Mask<DI>;

// pray_edge_value_untied: Kahan's cross product of the edge from its lower id.
HWY_INLINE VF edge_untied(DF df, VI ia, VF ax, VF ay, VI ib, VF bx, VF by) {
  const MF flip = hn::RebindMask(df, ia > ib);
  const VF lx = hn::IfThenElse(flip, bx, ax), ly = hn::IfThenElse(flip, by, ay);
  const VF hx = hn::IfThenElse(flip, ax, bx), hy = hn::IfThenElse(flip, ay, by);
  const VF t = ly * hx;
  const VF e = hn::MulAdd(ly, hx, hn::Neg(t));
  const VF f = hn::MulAdd(lx, hy, hn::Neg(t));
  const VF v = f - e;
  return hn::IfThenElse(flip, hn::Neg(v), v);
}

// pray_edge_tie: the perturbed sign of an exact zero, as +0 or -0.
HWY_INLINE VF edge_tie(DF df, VI ia, VF ax, VF ay, VF az, VI ib, VF bx, VF by, VF bz) {
  const VF zero = hn::Zero(df), one = hn::Set(df, 1.0f), minus = hn::Set(df, -1.0f);
  const MF flip = hn::RebindMask(df, ia > ib);
  const VF lx = hn::IfThenElse(flip, bx, ax), ly = hn::IfThenElse(flip, by, ay);
  const VF lz = hn::IfThenElse(flip, bz, az);
  const VF hx = hn::IfThenElse(flip, ax, bx), hy = hn::IfThenElse(flip, ay, by);
  const VF hz = hn::IfThenElse(flip, az, bz);
  const VF dy = hy - ly, dx = hx - lx;
  const MF lz_above = lz > hz, ly_pos = ly > zero;
  const VF edge_on = hn::IfThenElse(hn::Xor(lz_above, ly_pos), one, minus);
  const VF on_axis = hn::IfThenElse(lz_above, one, minus);
  const VF side =
      hn::IfThenElse(dy != zero, hn::Neg(dy),
                     hn::IfThenElse(dx != zero, dx, hn::IfThenElse(ly != zero, edge_on, on_axis)));
  const VF v = hn::CopySign(zero, side);
  return hn::IfThenElse(flip, hn::Neg(v), v);
}

// pray_exp_neg_core, lane by lane.
HWY_INLINE VF exp_neg_core(DF df, VF x) {
  const DI di;
  const VF shift = hn::Set(df, 12582912.0f);
  const VF n = hn::MulAdd(x, hn::Set(df, 1.44269504088896341f), shift) - shift;
  VF z = hn::MulAdd(n, hn::Set(df, -0.693359375f), x);
  z = hn::Neg(hn::MulAdd(n, hn::Set(df, 2.12194440e-4f), z));
  const VF z2 = z * z;
  VF p = hn::MulAdd(
      hn::MulAdd(hn::Set(df, 1.9875691500e-4f), z, hn::Set(df, 1.3981999507e-3f)), z2 * z2,
      hn::MulAdd(hn::MulAdd(hn::Set(df, 8.3334519073e-3f), z, hn::Set(df, 4.1665795894e-2f)), z2,
                 hn::MulAdd(hn::Set(df, 1.6666665459e-1f), z, hn::Set(df, 5.0000001201e-1f))));
  p = hn::MulAdd(p, z2, z) + hn::Set(df, 1.0f);
  const VI bits = hn::ShiftLeft<23>(hn::Set(di, 127) - hn::ConvertTo(di, n));
  return p * hn::BitCast(df, bits);
}

HWY_INLINE MF is_left(DF df, VF v) {  // !signbit(v)
  const DI di;
  return hn::RebindMask(df, hn::Not(hn::BitCast(di, v) < hn::Zero(di)));
}

// pray_host_fmin / fmax with their NaN rule (a NaN b yields a).
HWY_INLINE VF host_fmin(VF a, VF b) {
  return hn::IfThenElse(hn::Or(a < b, b != b), a, b);
}
HWY_INLINE VF host_fmax(VF a, VF b) {
  return hn::IfThenElse(hn::Or(a > b, b != b), a, b);
}

// One vector step of lanes [0, U N) (the kernel's phase A), U vectors of N
// lanes side by side: each stage runs for every vector before the next stage,
// so that the gathers of one vector wait while the other's arithmetic runs
// (the walk is a chain of dependent loads: tet -> opposite vertex -> edge
// signs -> exit -> next tet).  Writes redo and outcome of every lane and
// commits what is the common case.  The next tet and entry face are committed
// as soon as the exit is known (the next step's loads wait on nothing else);
// a lane whose segment then proves non-finite gets them back from prev_tet
// and prev_face in phase B.
#define PRAY_U for (int u = 0; u < U; ++u)
template <int U>
HWY_INLINE void vector_step(LaneState& st, const LaneFrame& f, bool adaptive) {
  const DF df;
  const DI di;
  const size_t N = hn::Lanes(df);
  const VF zero = hn::Zero(df);
  const VI izero = hn::Zero(di), ione = hn::Set(di, 1);
  const int32_t* tet_words = reinterpret_cast<const int32_t*>(f.tets);
  const int tf_n = f.optics->tf_n;
  const float* tf_records = f.optics->tf + 5 * tf_n;  // pray_tf_record(tf, n, k) at 16 (k + 1)

  MI on[U];
  VI tet[U], face[U], trec[U], d[U];
  // stage 1: the opposite vertex of the entry face
  PRAY_U {
    const size_t o = u * N;
    on[u] = hn::Load(di, st.active + o) != izero;
    tet[u] = hn::Load(di, st.tet + o);
    face[u] = hn::Load(di, st.face + o);
    hn::Store(tet[u], di, st.prev_tet + o);
    hn::Store(face[u], di, st.prev_face + o);
    trec[u] = hn::ShiftLeft<3>(hn::IfThenElseZero(on[u], tet[u]));  // 8 ints a tet: v[4], n[4]
    d[u] = hn::GatherIndex(di, tet_words, trec[u] + hn::And(face[u], hn::Set(di, 3)));
  }
  // stage 2: its position and scalar; the tet's vertices (for the exit face)
  VF dx[U], dy[U], dz[U], ds[U];
  VI v0[U], v1[U], v2[U];
  PRAY_U {
    const size_t o = u * N;
    const VI qi = hn::ShiftLeft<2>(d[u]);
    dx[u] = hn::GatherIndex(df, f.sv, qi) - hn::Load(df, st.px + o);
    dy[u] = hn::GatherIndex(df, f.sv, qi + ione) - hn::Load(df, st.py + o);
    dz[u] = hn::GatherIndex(df, f.sv, qi + hn::Set(di, 2));
    ds[u] = hn::GatherIndex(df, f.sv, qi + hn::Set(di, 3));
    v0[u] = hn::GatherIndex(di, tet_words, trec[u]);
    v1[u] = hn::GatherIndex(di, tet_words, trec[u] + ione);
    v2[u] = hn::GatherIndex(di, tet_words, trec[u] + hn::Set(di, 2));
  }
  // stage 3: the edge signs, the exit face, the next tet
  VF sa[U], sb[U], sc[U];
  MF r0[U], r1[U], r2[U], exit_ok[U];
  VI nb[U], cur_steps[U];
  PRAY_U {
    const size_t o = u * N;
    const VI i0 = hn::Load(di, st.id0 + o), i1 = hn::Load(di, st.id1 + o),
             i2 = hn::Load(di, st.id2 + o);
    const VF x0 = hn::Load(df, st.ux0 + o), x1 = hn::Load(df, st.ux1 + o),
             x2 = hn::Load(df, st.ux2 + o);
    const VF y0 = hn::Load(df, st.uy0 + o), y1 = hn::Load(df, st.uy1 + o),
             y2 = hn::Load(df, st.uy2 + o);
    const VF ua = edge_untied(df, d[u], dx[u], dy[u], i0, x0, y0);
    const VF ub = edge_untied(df, d[u], dx[u], dy[u], i1, x1, y1);
    const VF uc = edge_untied(df, d[u], dx[u], dy[u], i2, x2, y2);
    const MF tie_a = ua == zero, tie_b = ub == zero, tie_c = uc == zero;
    sa[u] = ua, sb[u] = ub, sc[u] = uc;
    if (!hn::AllFalse(df, hn::Or(tie_a, hn::Or(tie_b, tie_c)))) {  // views along the grid
      const VF oz0 = hn::Load(df, st.z0 + o), oz1 = hn::Load(df, st.z1 + o),
               oz2 = hn::Load(df, st.z2 + o);
      sa[u] = hn::IfThenElse(tie_a, edge_tie(df, d[u], dx[u], dy[u], dz[u], i0, x0, y0, oz0), ua);
      sb[u] = hn::IfThenElse(tie_b, edge_tie(df, d[u], dx[u], dy[u], dz[u], i1, x1, y1, oz1), ub);
      sc[u] = hn::IfThenElse(tie_c, edge_tie(df, d[u], dx[u], dy[u], dz[u], i2, x2, y2, oz2), uc);
    }
    const MF la = is_left(df, sa[u]), lb = is_left(df, sb[u]), lc = is_left(df, sc[u]);
    r0[u] = hn::AndNot(lc, lb);                                    // lb && !lc
    r1[u] = hn::AndNot(r0[u], hn::AndNot(la, lc));                 // !r0 && lc && !la
    r2[u] = hn::AndNot(hn::Or(r0[u], r1[u]), hn::AndNot(lb, la));  // !r0 && !r1 && la && !lb
    const MI r0i = hn::RebindMask(di, r0[u]), r1i = hn::RebindMask(di, r1[u]);
    const VI gone = hn::IfThenElse(r0i, i0, hn::IfThenElse(r1i, i1, i2));
    // the exit face is opposite the replaced vertex
    const VI k = hn::IfThenElse(
        v0[u] == gone, izero,
        hn::IfThenElse(v1[u] == gone, ione,
                       hn::IfThenElse(v2[u] == gone, hn::Set(di, 2), hn::Set(di, 3))));
    nb[u] = hn::GatherIndex(di, tet_words, trec[u] + hn::Set(di, 4) + k);
    cur_steps[u] = hn::Load(di, st.steps + o);
    exit_ok[u] = hn::And(hn::And(hn::RebindMask(df, on[u]),
                                 hn::RebindMask(df, cur_steps[u] < hn::Set(di, f.step_cap))),
                         hn::Or(r0[u], hn::Or(r1[u], r2[u])));
    const MI move = hn::AndNot(nb[u] < izero, hn::RebindMask(di, exit_ok[u]));
    hn::Store(hn::IfThenElse(move, hn::ShiftRight<2>(nb[u]), tet[u]), di, st.tet + o);
    hn::Store(hn::IfThenElse(move, hn::And(nb[u], hn::Set(di, 3)), face[u]), di, st.face + o);
  }
  // stage 4: the exit point, the segment, the commit
  PRAY_U {
    const size_t o = u * N;
    const VI i0 = hn::Load(di, st.id0 + o), i1 = hn::Load(di, st.id1 + o),
             i2 = hn::Load(di, st.id2 + o);
    const VF x0 = hn::Load(df, st.ux0 + o), x1 = hn::Load(df, st.ux1 + o),
             x2 = hn::Load(df, st.ux2 + o);
    const VF y0 = hn::Load(df, st.uy0 + o), y1 = hn::Load(df, st.uy1 + o),
             y2 = hn::Load(df, st.uy2 + o);
    const VF l0 = hn::Load(df, st.lam0 + o), l1 = hn::Load(df, st.lam1 + o),
             l2 = hn::Load(df, st.lam2 + o);
    const VF zi = hn::Load(df, st.z_in + o), si = hn::Load(df, st.s_in + o);
    const VF oz0 = hn::Load(df, st.z0 + o), oz1 = hn::Load(df, st.z1 + o),
             oz2 = hn::Load(df, st.z2 + o);
    const VF os0 = hn::Load(df, st.s0 + o), os1 = hn::Load(df, st.s1 + o),
             os2 = hn::Load(df, st.s2 + o);
    const MF R0 = r0[u], R1 = r1[u], R2 = r2[u];
    // pray_ray_step's weights and the exit face's slots
    const VF w0 = hn::IfThenElse(R0, l0, hn::IfThenElse(R1, sc[u], hn::Neg(sb[u])));
    const VF w1 = hn::IfThenElse(R0, hn::Neg(sc[u]), hn::IfThenElse(R1, l1, sa[u]));
    const VF w2 = hn::IfThenElse(R0, sb[u], hn::IfThenElse(R1, hn::Neg(sa[u]), l2));
    const VF nz0 = hn::IfThenElse(R0, dz[u], oz0), nz1 = hn::IfThenElse(R1, dz[u], oz1),
             nz2 = hn::IfThenElse(R2, dz[u], oz2);
    const VF ns0 = hn::IfThenElse(R0, ds[u], os0), ns1 = hn::IfThenElse(R1, ds[u], os1),
             ns2 = hn::IfThenElse(R2, ds[u], os2);
    // pray_interpolate
    const VF sum = w0 + w1 + w2;
    const VF inv = hn::Set(df, 1.0f) / sum;
    const MF pos = sum > zero;
    const VF zo = hn::IfThenElse(pos, (w0 * nz0 + w1 * nz1 + w2 * nz2) * inv, zi);
    const VF so = hn::IfThenElse(pos, (w0 * ns0 + w1 * ns1 + w2 * ns2) * inv, si);
    const VF screen_len = host_fmax(zi - zo, zero);
    // the segment [sf, sg] of length len: the screen's, or (perspective) the
    // eye space's, as pray_lens_segment computes it
    VF len = screen_len, sf = si, sg = so;
    if (f.lens.perspective) {
      len = hn::Load(df, st.ray_scale + o) * (screen_len / (zi * zo));
      sf = si / zi;
      sg = so / zo;
    }
    const VF acc_t = hn::Load(df, st.at + o);
    const VI piece = hn::Load(di, st.last_piece + o);
    const VI hint =
        hn::IfThenElse(piece < hn::Set(di, -1), hn::Set(di, -1),
                       hn::IfThenElse(piece > hn::Set(di, tf_n - 1), hn::Set(di, tf_n - 1), piece));
    VF lo, hi, origin, cslope, vr, vg, vb, va, dr, dg, db, dA;
    const int32_t h0 = hn::GetLane(hint);
    if (hn::AllTrue(di, hint == hn::Set(di, h0))) {  // one piece for all lanes: broadcasts
      const float* rec = tf_records + PRAY_TF_RECORD * (h0 + 1);
      lo = hn::Set(df, rec[PRAY_TF_LO]), hi = hn::Set(df, rec[PRAY_TF_HI]);
      origin = hn::Set(df, rec[PRAY_TF_ORIGIN]), cslope = hn::Set(df, rec[PRAY_TF_COLOUR_SLOPE]);
      vr = hn::Set(df, rec[PRAY_TF_VALUE + 0]), vg = hn::Set(df, rec[PRAY_TF_VALUE + 1]);
      vb = hn::Set(df, rec[PRAY_TF_VALUE + 2]), va = hn::Set(df, rec[PRAY_TF_VALUE + 3]);
      dr = hn::Set(df, rec[PRAY_TF_SLOPE + 0]), dg = hn::Set(df, rec[PRAY_TF_SLOPE + 1]);
      db = hn::Set(df, rec[PRAY_TF_SLOPE + 2]), dA = hn::Set(df, rec[PRAY_TF_SLOPE + 3]);
    } else {
      const VI ri = hn::ShiftLeft<4>(hint + ione);
      lo = hn::GatherIndex(df, tf_records, ri + hn::Set(di, PRAY_TF_LO));
      hi = hn::GatherIndex(df, tf_records, ri + hn::Set(di, PRAY_TF_HI));
      origin = hn::GatherIndex(df, tf_records, ri + hn::Set(di, PRAY_TF_ORIGIN));
      cslope = hn::GatherIndex(df, tf_records, ri + hn::Set(di, PRAY_TF_COLOUR_SLOPE));
      vr = hn::GatherIndex(df, tf_records, ri + hn::Set(di, PRAY_TF_VALUE + 0));
      vg = hn::GatherIndex(df, tf_records, ri + hn::Set(di, PRAY_TF_VALUE + 1));
      vb = hn::GatherIndex(df, tf_records, ri + hn::Set(di, PRAY_TF_VALUE + 2));
      va = hn::GatherIndex(df, tf_records, ri + hn::Set(di, PRAY_TF_VALUE + 3));
      dr = hn::GatherIndex(df, tf_records, ri + hn::Set(di, PRAY_TF_SLOPE + 0));
      dg = hn::GatherIndex(df, tf_records, ri + hn::Set(di, PRAY_TF_SLOPE + 1));
      db = hn::GatherIndex(df, tf_records, ri + hn::Set(di, PRAY_TF_SLOPE + 2));
      dA = hn::GatherIndex(df, tf_records, ri + hn::Set(di, PRAY_TF_SLOPE + 3));
    }
    const VF sm = hn::Set(df, 0.5f) * (sf + sg);
    const VF uu = sm - origin;  // pray_tf_record_value
    const VF mr = hn::MulAdd(uu, dr, vr), mg = hn::MulAdd(uu, dg, vg), mb = hn::MulAdd(uu, db, vb),
             ma = hn::MulAdd(uu, dA, va);
    const VF dsc = hn::Abs(sg - sf);
    const VF dc = cslope * dsc;
    const VF da = hn::Abs(dA) * dsc;
    const VF moment = len * (da + ma * ma * len) * hn::Set(df, 0.083333333333333333f);
    const VF tau = ma * len;
    const MF in_range = hn::And(tau <= hn::Set(df, 87.0f), tau >= hn::Set(df, -88.0f));
    const VF keep = exp_neg_core(df, hn::IfThenElseZero(in_range, tau));
    const VF wt = acc_t * (hn::Set(df, 1.0f) - keep);
    const VF t_new = acc_t * keep;
    const MF walk_ok = hn::And(exit_ok[u], hn::And(hn::IsFinite(len), hn::IsFinite(sg)));
    const MF empty = hn::Not(len > zero);
    MF piece_ok;
    VF spent = zero;
    if (adaptive) {  // pray_record_piece's budget (pray_within_budget)
      const MF holds = hn::And(hn::And(lo <= sf, sf < hi), hn::And(lo <= sg, sg < hi));
      spent = hn::Load(df, st.err + o) + acc_t * dc * host_fmin(hn::Set(df, 0.5f), moment);
      const MF bound = spent <= hn::Set(df, f.optics->tolerance) *
                                    (hn::Set(df, 1.0f) - hn::Set(df, 0.5f) * t_new);
      piece_ok = hn::Or(empty, hn::And(holds, bound));
    } else {
      piece_ok = hn::And(lo <= sm, sm < hi);
    }
    const MF seg_ok = hn::And(hn::And(in_range, hn::RebindMask(df, hint == piece)), piece_ok);
    const MF ok = hn::And(walk_ok, seg_ok);
    const MI walk_i = hn::RebindMask(di, walk_ok), ok_i = hn::RebindMask(di, ok);
    // phase B: 1 redoes the whole step, 2 only integrates the segment
    const VI redo = hn::IfThenElseZero(
        on[u],
        hn::IfThenElse(
            walk_i, hn::IfThenElseZero(hn::Not(hn::RebindMask(di, seg_ok)), hn::Set(di, 2)), ione));
    const MI term = hn::And(ok_i, hn::RebindMask(di, t_new <= hn::Set(df, f.cutoff)));
    const VI outcome = hn::IfThenElseZero(
        walk_i, hn::IfThenElse(term, hn::Set(di, 2), hn::IfThenElseZero(nb[u] < izero, ione)));
    hn::Store(redo, di, st.redo + o);
    hn::Store(outcome, di, st.outcome + o);
    hn::Store(len, df, st.seg_len + o);
    hn::Store(sf, df, st.seg_from + o);
    // commit: the walk where walk_ok, the accumulator where ok
    const MF w_r0 = hn::And(walk_ok, R0), w_r1 = hn::And(walk_ok, R1), w_r2 = hn::And(walk_ok, R2);
    hn::Store(hn::IfThenElse(hn::RebindMask(di, w_r0), d[u], i0), di, st.id0 + o);
    hn::Store(hn::IfThenElse(hn::RebindMask(di, w_r1), d[u], i1), di, st.id1 + o);
    hn::Store(hn::IfThenElse(hn::RebindMask(di, w_r2), d[u], i2), di, st.id2 + o);
    hn::Store(hn::IfThenElse(w_r0, dx[u], x0), df, st.ux0 + o);
    hn::Store(hn::IfThenElse(w_r1, dx[u], x1), df, st.ux1 + o);
    hn::Store(hn::IfThenElse(w_r2, dx[u], x2), df, st.ux2 + o);
    hn::Store(hn::IfThenElse(w_r0, dy[u], y0), df, st.uy0 + o);
    hn::Store(hn::IfThenElse(w_r1, dy[u], y1), df, st.uy1 + o);
    hn::Store(hn::IfThenElse(w_r2, dy[u], y2), df, st.uy2 + o);
    hn::Store(hn::IfThenElse(walk_ok, nz0, oz0), df, st.z0 + o);
    hn::Store(hn::IfThenElse(walk_ok, nz1, oz1), df, st.z1 + o);
    hn::Store(hn::IfThenElse(walk_ok, nz2, oz2), df, st.z2 + o);
    hn::Store(hn::IfThenElse(walk_ok, ns0, os0), df, st.s0 + o);
    hn::Store(hn::IfThenElse(walk_ok, ns1, os1), df, st.s1 + o);
    hn::Store(hn::IfThenElse(walk_ok, ns2, os2), df, st.s2 + o);
    hn::Store(hn::IfThenElse(walk_ok, w0, l0), df, st.lam0 + o);
    hn::Store(hn::IfThenElse(walk_ok, w1, l1), df, st.lam1 + o);
    hn::Store(hn::IfThenElse(walk_ok, w2, l2), df, st.lam2 + o);
    hn::Store(hn::IfThenElse(walk_ok, zo, zi), df, st.z_in + o);
    hn::Store(hn::IfThenElse(walk_ok, so, si), df, st.s_in + o);
    hn::Store(hn::IfThenElse(walk_i, cur_steps[u] + ione, cur_steps[u]), di, st.steps + o);
    const VF path = hn::Load(df, st.path + o);
    hn::Store(hn::IfThenElse(walk_ok, path + len, path), df, st.path + o);
    const VF ar = hn::Load(df, st.ar + o), ag = hn::Load(df, st.ag + o),
             ab = hn::Load(df, st.ab + o);
    hn::Store(hn::IfThenElse(ok, ar + wt * mr, ar), df, st.ar + o);
    hn::Store(hn::IfThenElse(ok, ag + wt * mg, ag), df, st.ag + o);
    hn::Store(hn::IfThenElse(ok, ab + wt * mb, ab), df, st.ab + o);
    hn::Store(hn::IfThenElse(ok, t_new, acc_t), df, st.at + o);
    if (adaptive) {
      const MF cached = hn::AndNot(empty, ok);  // ok && !empty
      const MI cached_i = hn::RebindMask(di, cached);
      hn::Store(hn::IfThenElse(cached, sg, hn::Load(df, st.last_s + o)), df, st.last_s + o);
      hn::Store(hn::IfThenElse(cached, spent, hn::Load(df, st.err + o)), df, st.err + o);
      hn::Store(hn::IfThenElse(cached_i, ione, hn::Load(di, st.has_last + o)), di, st.has_last + o);
      const hn::RebindToUnsigned<DI> du;
      const auto cheap = hn::Load(du, st.cheap + o);
      hn::Store(hn::IfThenElse(hn::RebindMask(du, cached_i), cheap + hn::Set(du, 1u), cheap), du,
                st.cheap + o);
    }
  }
}
#undef PRAY_U

#ifndef PRAY_LANE_GROUPS
#define PRAY_LANE_GROUPS 2  // vectors walked side by side (vector_step's U)
#endif

HWY_NOINLINE void TraceLanes(const LaneFrame& f, const LaneRay* rays, int n,
                             RayResult<float>* out) {
  const DF df;
  const DI di;
  constexpr int U = PRAY_LANE_GROUPS;
  const int per = int(hn::Lanes(df)), lanes = U * per;
  const bool adaptive = f.optics->integrator == PRAY_INTEGRATOR_AUTO;
  LaneState st;
  int next = 0, running = 0;
  for (int l = 0; l < lanes; ++l) {
    lane_idle(st, l);
    if (next < n) lane_start(st, l, f, rays, next++), ++running;
  }
  uint8_t bits[8];
  while (running > 0) {
    vector_step<U>(st, f, adaptive);
    for (int u = 0; u < U; ++u) {
      const VI attention =
          hn::Or(hn::Load(di, st.redo + u * per), hn::Load(di, st.outcome + u * per));
      const MI todo = attention != hn::Zero(di);
      if (hn::AllFalse(di, todo)) continue;
      hn::StoreMaskBits(di, todo, bits);
      uint32_t mask = uint32_t(bits[0]) | (per > 8 ? uint32_t(bits[1]) << 8 : 0u);
      while (mask) {
        const int l = u * per + __builtin_ctz(mask);
        mask &= mask - 1;
        if (lane_scalar(st, l, f, rays[st.ray[l]])) {
          lane_finish(st, l, rays[st.ray[l]], out);
          lane_idle(st, l);
          if (next < n)
            lane_start(st, l, f, rays, next++);
          else
            --running;
        }
      }
    }
  }
}

HWY_NOINLINE int LaneCount() {
  return PRAY_LANE_GROUPS * int(hn::Lanes(DF()));
}

#else
#define PRAY_LANES_HERE 0
HWY_NOINLINE void TraceLanes(const LaneFrame&, const LaneRay*, int, RayResult<float>*) {}
HWY_NOINLINE int LaneCount() {
  return 0;
}
#endif
#undef PRAY_LANES_HERE

}  // namespace HWY_NAMESPACE
}  // namespace pray
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <vector>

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
