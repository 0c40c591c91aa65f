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
bool ray_lanes_cover(int, int) { return false; }
std::string ray_lanes_target() { return ""; }
int ray_lanes_width() { return 0; }
void trace_ray_lanes(const LaneFrame&, const LaneRay*, int, RayResult<float>*) {}
}  // namespace pray
#else
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/cpu/ray_lanes.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"
#include "render/cpu/ray_lanes.h"

#ifndef PRAY_RAY_LANES_ONCE
#define PRAY_RAY_LANES_ONCE
namespace pray {
namespace lanes_detail {

constexpr int kMaxLanes = 16;  // AVX3: 16 floats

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
  float px[kMaxLanes], py[kMaxLanes], path[kMaxLanes];
  int32_t steps[kMaxLanes], status[kMaxLanes], active[kMaxLanes];
  // phase A's verdict: redo 1 = the whole step in scalar code, 2 = only the
  // segment (committed walk); outcome 1 = exited the mesh, 2 = terminated
  int32_t redo[kMaxLanes], outcome[kMaxLanes];
  float seg_len[kMaxLanes], seg_from[kMaxLanes];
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
  st.last_piece[l] = km::pray_tf_piece_from_f(f.optics->tf, f.optics->tf_n, r.s_in, st.last_piece[l]);
}

// Lane l starts ray i of the list (the kernel's set-up for one pixel).
inline void lane_start(LaneState& st, int l, const LaneFrame& f, const LaneRay* rays, int i) {
  st.ray[l] = i;
  st.entry[l] = 0;
  st.steps[l] = 0;
  st.status[l] = PRAY_RAY_ENTERED;
  st.path[l] = 0;
  st.ar[l] = st.ag[l] = st.ab[l] = 0;
  st.at[l] = 1;
  st.last_s[l] = 0;
  st.last_piece[l] = -1;
  st.has_last[l] = 0;
  st.cheap[l] = st.exact[l] = 0;
  st.redo[l] = st.outcome[l] = 0;
  st.seg_len[l] = st.seg_from[l] = 0;
  st.px[l] = rays[i].px;
  st.py[l] = rays[i].py;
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
  st.px[l] = st.py[l] = st.path[l] = 0;
  st.steps[l] = st.status[l] = 0;
  st.redo[l] = st.outcome[l] = 0;
  st.seg_len[l] = st.seg_from[l] = 0;
  st.ray[l] = -1;
}

inline void lane_finish(const LaneState& st, int l, RayResult<float>* out) {
  RayResult<float>& r = out[st.ray[l]];
  r.r = st.ar[l], r.g = st.ag[l], r.b = st.ab[l], r.a = 1.0f - st.at[l];
  r.path = st.path[l];
  r.steps = st.steps[l];
  r.status = unsigned(st.status[l]);
  r.cheap_pieces = st.cheap[l];
  r.exact_pieces = st.exact[l];
}

// Phase B for lane l (the kernel's, one lane): the step or segment that the
// vector step left, the next entry, the end of the ray.  Returns whether the
// ray is finished.
inline bool lane_scalar(LaneState& st, int l, const LaneFrame& f, const LaneRay& ray) {
  bool done = false, exited = st.outcome[l] == 1;
  if (st.outcome[l] == 2) {
    st.status[l] |= PRAY_RAY_TERMINATED;
    done = true;
  } else if (st.redo[l]) {
    float len = st.seg_len[l], sa = st.seg_from[l], sb = st.s_in[l];
    if (st.redo[l] == 1) {
      km::PrayRay_f r = ray_from_lane(st, l);
      if (st.steps[l] >= f.step_cap) {
        st.status[l] |= PRAY_RAY_LOST;
        done = true;
      } else {
        int degenerate = 0;
        const int where =
            km::pray_ray_step_f(&r, f.tets, f.sv, st.px[l], st.py[l], &len, &sa, &sb, &degenerate);
        st.steps[l] += 1;
        if (degenerate) st.status[l] |= PRAY_RAY_DEGENERATE;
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
      km::pray_integrate_segment_f(&acc, f.optics, len, sa, sb);
      st.ar[l] = acc.r, st.ag[l] = acc.g, st.ab[l] = acc.b, st.at[l] = acc.t;
      st.last_s[l] = acc.last_s, st.last_piece[l] = acc.last_piece, st.has_last[l] = acc.has_last;
      st.cheap[l] = acc.cheap_pieces, st.exact[l] = acc.exact_pieces;
      if (acc.t <= f.cutoff) {
        st.status[l] |= PRAY_RAY_TERMINATED;
        done = true;
      }
    }
  }
  if (!done && exited) {  // the next entry face, near to far
    if (++st.entry[l] < ray.count)
      lane_enter(st, l, f, ray);
    else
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

#if HWY_NATIVE_FMA && HWY_TARGET != HWY_SCALAR && HWY_TARGET != HWY_EMU128 && \
    HWY_MAX_BYTES <= 64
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
  const VF side = hn::IfThenElse(
      dy != zero, hn::Neg(dy),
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
HWY_INLINE VF host_fmin(VF a, VF b) { return hn::IfThenElse(hn::Or(a < b, b != b), a, b); }
HWY_INLINE VF host_fmax(VF a, VF b) { return hn::IfThenElse(hn::Or(a > b, b != b), a, b); }

// One vector step of lanes [0, N) (the kernel's phase A).  Writes redo and
// outcome of every lane and commits what is the common case.
HWY_INLINE void vector_step(LaneState& st, const LaneFrame& f, bool adaptive) {
  const DF df;
  const DI di;
  const VF zero = hn::Zero(df);
  const VI izero = hn::Zero(di), ione = hn::Set(di, 1);
  const int32_t* tet_words = reinterpret_cast<const int32_t*>(f.tets);
  const int tf_n = f.optics->tf_n;

  const MI on = hn::Load(di, st.active) != izero;
  const MF onf = hn::RebindMask(df, on);
  const VI i0 = hn::Load(di, st.id0), i1 = hn::Load(di, st.id1), i2 = hn::Load(di, st.id2);
  const VF l0 = hn::Load(df, st.lam0), l1 = hn::Load(df, st.lam1), l2 = hn::Load(df, st.lam2);
  const VF zi = hn::Load(df, st.z_in), si = hn::Load(df, st.s_in);
  const VF x0 = hn::Load(df, st.ux0), x1 = hn::Load(df, st.ux1), x2 = hn::Load(df, st.ux2);
  const VF y0 = hn::Load(df, st.uy0), y1 = hn::Load(df, st.uy1), y2 = hn::Load(df, st.uy2);
  const VF oz0 = hn::Load(df, st.z0), oz1 = hn::Load(df, st.z1), oz2 = hn::Load(df, st.z2);
  const VF os0 = hn::Load(df, st.s0), os1 = hn::Load(df, st.s1), os2 = hn::Load(df, st.s2);
  const VI tet = hn::IfThenElseZero(on, hn::Load(di, st.tet));
  const VI face = hn::And(hn::Load(di, st.face), hn::Set(di, 3));
  const VI trec = hn::ShiftLeft<3>(tet);  // 8 ints a tet: v[4], n[4]
  const VI d = hn::GatherIndex(di, tet_words, trec + face);
  const VI qi = hn::ShiftLeft<2>(d);
  const VF dx = hn::GatherIndex(df, f.sv, qi) - hn::Load(df, st.px);
  const VF dy = hn::GatherIndex(df, f.sv, qi + ione) - hn::Load(df, st.py);
  const VF dz = hn::GatherIndex(df, f.sv, qi + hn::Set(di, 2));
  const VF ds = hn::GatherIndex(df, f.sv, qi + hn::Set(di, 3));
  const VF ua = edge_untied(df, d, dx, dy, i0, x0, y0);
  const VF ub = edge_untied(df, d, dx, dy, i1, x1, y1);
  const VF uc = edge_untied(df, d, dx, dy, i2, x2, y2);
  const MF tie_a = ua == zero, tie_b = ub == zero, tie_c = uc == zero;
  VF sa = ua, sb = ub, sc = uc;
  if (!hn::AllFalse(df, hn::Or(tie_a, hn::Or(tie_b, tie_c)))) {  // views along the grid
    sa = hn::IfThenElse(tie_a, edge_tie(df, d, dx, dy, dz, i0, x0, y0, oz0), ua);
    sb = hn::IfThenElse(tie_b, edge_tie(df, d, dx, dy, dz, i1, x1, y1, oz1), ub);
    sc = hn::IfThenElse(tie_c, edge_tie(df, d, dx, dy, dz, i2, x2, y2, oz2), uc);
  }
  const MF la = is_left(df, sa), lb = is_left(df, sb), lc = is_left(df, sc);
  const MF r0 = hn::AndNot(lc, lb);                              // lb && !lc
  const MF r1 = hn::AndNot(r0, hn::AndNot(la, lc));              // !r0 && lc && !la
  const MF r2 = hn::AndNot(hn::Or(r0, r1), hn::AndNot(lb, la));  // !r0 && !r1 && la && !lb
  const VF w0 = hn::IfThenElse(r0, l0, hn::IfThenElse(r1, sc, hn::Neg(sb)));
  const VF w1 = hn::IfThenElse(r0, hn::Neg(sc), hn::IfThenElse(r1, l1, sa));
  const VF w2 = hn::IfThenElse(r0, sb, hn::IfThenElse(r1, hn::Neg(sa), l2));
  const VF nz0 = hn::IfThenElse(r0, dz, oz0), nz1 = hn::IfThenElse(r1, dz, oz1),
           nz2 = hn::IfThenElse(r2, dz, oz2);
  const VF ns0 = hn::IfThenElse(r0, ds, os0), ns1 = hn::IfThenElse(r1, ds, os1),
           ns2 = hn::IfThenElse(r2, ds, os2);
  const MI r0i = hn::RebindMask(di, r0), r1i = hn::RebindMask(di, r1);
  const VI gone = hn::IfThenElse(r0i, i0, hn::IfThenElse(r1i, i1, i2));
  // pray_interpolate
  const VF sum = w0 + w1 + w2;
  const VF inv = hn::Set(df, 1.0f) / sum;
  const MF pos = sum > zero;
  const VF zo = hn::IfThenElse(pos, (w0 * nz0 + w1 * nz1 + w2 * nz2) * inv, zi);
  const VF so = hn::IfThenElse(pos, (w0 * ns0 + w1 * ns1 + w2 * ns2) * inv, si);
  const VF len = host_fmax(zi - zo, zero);
  // the exit face is opposite the replaced vertex
  const VI v0 = hn::GatherIndex(di, tet_words, trec), v1 = hn::GatherIndex(di, tet_words, trec + ione);
  const VI v2 = hn::GatherIndex(di, tet_words, trec + hn::Set(di, 2));
  const VI k = hn::IfThenElse(
      v0 == gone, izero,
      hn::IfThenElse(v1 == gone, ione, hn::IfThenElse(v2 == gone, hn::Set(di, 2), hn::Set(di, 3))));
  const VI nb = hn::GatherIndex(di, tet_words, trec + hn::Set(di, 4) + k);
  // the segment [s_in, so] of length len
  const VF sf = si, acc_t = hn::Load(df, st.at);
  const VI piece = hn::Load(di, st.last_piece), cur_steps = hn::Load(di, st.steps);
  const VI hint = hn::IfThenElse(piece < hn::Set(di, -1), hn::Set(di, -1),
                                 hn::IfThenElse(piece > hn::Set(di, tf_n - 1), hn::Set(di, tf_n - 1),
                                                piece));
  const float* tf_records = f.optics->tf + 5 * tf_n;  // pray_tf_record(tf, n, k) at 16 (k + 1)
  VF lo, hi, origin, cslope, vr, vg, vb, va, dr, dg, db, dA;
  {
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
  }
  const VF sm = hn::Set(df, 0.5f) * (sf + so);
  const VF u = sm - origin;  // pray_tf_record_value
  const VF mr = hn::MulAdd(u, dr, vr), mg = hn::MulAdd(u, dg, vg), mb = hn::MulAdd(u, db, vb),
           ma = hn::MulAdd(u, dA, va);
  const VF dsc = hn::Abs(so - sf);
  const VF dc = cslope * dsc;
  const VF da = hn::Abs(dA) * dsc;
  const VF moment = len * (da + ma * ma * len) * hn::Set(df, 0.083333333333333333f);
  const VF tau = ma * len;
  const MF in_range = hn::And(tau <= hn::Set(df, 87.0f), tau >= hn::Set(df, -88.0f));
  const VF keep = exp_neg_core(df, hn::IfThenElseZero(in_range, tau));
  const VF wt = acc_t * (hn::Set(df, 1.0f) - keep);
  const VF t_new = acc_t * keep;
  const MF walk_ok = hn::And(
      hn::And(hn::And(onf, hn::RebindMask(df, cur_steps < hn::Set(di, f.step_cap))),
              hn::Or(r0, hn::Or(r1, r2))),
      hn::And(hn::IsFinite(len), hn::IsFinite(so)));
  const MF empty = hn::Not(len > zero);
  MF piece_ok;
  if (adaptive) {
    const MF holds = hn::And(hn::And(lo <= sf, sf < hi), hn::And(lo <= so, so < hi));
    const MF bound =
        acc_t * dc * host_fmin(hn::Set(df, 0.5f), moment) <= hn::Set(df, f.optics->tolerance);
    piece_ok = hn::Or(empty, hn::And(holds, bound));
  } else {
    piece_ok = hn::And(lo <= sm, sm < hi);
  }
  const MF seg_ok = hn::And(hn::And(in_range, hn::RebindMask(df, hint == piece)), piece_ok);
  const MF ok = hn::And(walk_ok, seg_ok);
  const MI walk_i = hn::RebindMask(di, walk_ok), ok_i = hn::RebindMask(di, ok);
  // phase B: 1 redoes the whole step, 2 only integrates the segment
  const VI redo = hn::IfThenElseZero(
      on, hn::IfThenElse(walk_i, hn::IfThenElseZero(hn::Not(hn::RebindMask(di, seg_ok)),
                                                    hn::Set(di, 2)),
                         ione));
  const MI term = hn::And(ok_i, hn::RebindMask(di, t_new <= hn::Set(df, f.cutoff)));
  const VI outcome = hn::IfThenElseZero(
      walk_i, hn::IfThenElse(term, hn::Set(di, 2), hn::IfThenElseZero(nb < izero, ione)));
  hn::Store(redo, di, st.redo);
  hn::Store(outcome, di, st.outcome);
  hn::Store(len, df, st.seg_len);
  hn::Store(sf, df, st.seg_from);
  // commit: the walk where walk_ok, the accumulator where ok
  const MF w_r0 = hn::And(walk_ok, r0), w_r1 = hn::And(walk_ok, r1), w_r2 = hn::And(walk_ok, r2);
  hn::Store(hn::IfThenElse(hn::RebindMask(di, w_r0), d, i0), di, st.id0);
  hn::Store(hn::IfThenElse(hn::RebindMask(di, w_r1), d, i1), di, st.id1);
  hn::Store(hn::IfThenElse(hn::RebindMask(di, w_r2), d, i2), di, st.id2);
  hn::Store(hn::IfThenElse(w_r0, dx, x0), df, st.ux0);
  hn::Store(hn::IfThenElse(w_r1, dx, x1), df, st.ux1);
  hn::Store(hn::IfThenElse(w_r2, dx, x2), df, st.ux2);
  hn::Store(hn::IfThenElse(w_r0, dy, y0), df, st.uy0);
  hn::Store(hn::IfThenElse(w_r1, dy, y1), df, st.uy1);
  hn::Store(hn::IfThenElse(w_r2, dy, y2), df, st.uy2);
  hn::Store(hn::IfThenElse(walk_ok, nz0, oz0), df, st.z0);
  hn::Store(hn::IfThenElse(walk_ok, nz1, oz1), df, st.z1);
  hn::Store(hn::IfThenElse(walk_ok, nz2, oz2), df, st.z2);
  hn::Store(hn::IfThenElse(walk_ok, ns0, os0), df, st.s0);
  hn::Store(hn::IfThenElse(walk_ok, ns1, os1), df, st.s1);
  hn::Store(hn::IfThenElse(walk_ok, ns2, os2), df, st.s2);
  hn::Store(hn::IfThenElse(walk_ok, w0, l0), df, st.lam0);
  hn::Store(hn::IfThenElse(walk_ok, w1, l1), df, st.lam1);
  hn::Store(hn::IfThenElse(walk_ok, w2, l2), df, st.lam2);
  hn::Store(hn::IfThenElse(walk_ok, zo, zi), df, st.z_in);
  hn::Store(hn::IfThenElse(walk_ok, so, si), df, st.s_in);
  const MI move = hn::AndNot(nb < izero, walk_i);  // walk_ok && nb >= 0
  hn::Store(hn::IfThenElse(move, hn::ShiftRight<2>(nb), hn::Load(di, st.tet)), di, st.tet);
  hn::Store(hn::IfThenElse(move, hn::And(nb, hn::Set(di, 3)), hn::Load(di, st.face)), di, st.face);
  hn::Store(hn::IfThenElse(walk_i, cur_steps + ione, cur_steps), di, st.steps);
  const VF path = hn::Load(df, st.path);
  hn::Store(hn::IfThenElse(walk_ok, path + len, path), df, st.path);
  const VF ar = hn::Load(df, st.ar), ag = hn::Load(df, st.ag), ab = hn::Load(df, st.ab);
  hn::Store(hn::IfThenElse(ok, ar + wt * mr, ar), df, st.ar);
  hn::Store(hn::IfThenElse(ok, ag + wt * mg, ag), df, st.ag);
  hn::Store(hn::IfThenElse(ok, ab + wt * mb, ab), df, st.ab);
  hn::Store(hn::IfThenElse(ok, t_new, acc_t), df, st.at);
  if (adaptive) {
    const MF cached = hn::AndNot(empty, ok);  // ok && !empty
    const MI cached_i = hn::RebindMask(di, cached);
    hn::Store(hn::IfThenElse(cached, so, hn::Load(df, st.last_s)), df, st.last_s);
    hn::Store(hn::IfThenElse(cached_i, ione, hn::Load(di, st.has_last)), di, st.has_last);
    const hn::RebindToUnsigned<DI> du;
    const auto cheap = hn::Load(du, st.cheap);
    hn::Store(hn::IfThenElse(hn::RebindMask(du, cached_i), cheap + hn::Set(du, 1u), cheap), du,
              st.cheap);
  }
}

HWY_NOINLINE void TraceLanes(const LaneFrame& f, const LaneRay* rays, int n,
                             RayResult<float>* out) {
  const DF df;
  const DI di;
  const int lanes = int(hn::Lanes(df));
  const bool adaptive = f.optics->integrator == PRAY_INTEGRATOR_AUTO;
  LaneState st;
  int next = 0, running = 0;
  for (int l = 0; l < lanes; ++l) {
    lane_idle(st, l);
    if (next < n) lane_start(st, l, f, rays, next++), ++running;
  }
  uint8_t bits[8];
  while (running > 0) {
    vector_step(st, f, adaptive);
    const VI attention = hn::Or(hn::Load(di, st.redo), hn::Load(di, st.outcome));
    const MI todo = attention != hn::Zero(di);
    if (hn::AllFalse(di, todo)) continue;
    hn::StoreMaskBits(di, todo, bits);
    uint32_t mask = uint32_t(bits[0]) | (lanes > 8 ? uint32_t(bits[1]) << 8 : 0u);
    while (mask) {
      const int l = __builtin_ctz(mask);
      mask &= mask - 1;
      if (lane_scalar(st, l, f, rays[st.ray[l]])) {
        lane_finish(st, l, out);
        lane_idle(st, l);
        if (next < n)
          lane_start(st, l, f, rays, next++);
        else
          --running;
      }
    }
  }
}

HWY_NOINLINE int LaneCount() { return int(hn::Lanes(DF())); }

#else
#define PRAY_LANES_HERE 0
HWY_NOINLINE void TraceLanes(const LaneFrame&, const LaneRay*, int, RayResult<float>*) {}
HWY_NOINLINE int LaneCount() { return 0; }
#endif
#undef PRAY_LANES_HERE

}  // namespace HWY_NAMESPACE
}  // namespace pray
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <cstdlib>
#include <cstring>

namespace pray {
HWY_EXPORT(TraceLanes);
HWY_EXPORT(LaneCount);

namespace {
bool lanes_switched_off() {
  const char* v = std::getenv("PRAY_CPU_LANES");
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
  HWY_DYNAMIC_DISPATCH(TraceLanes)(frame, rays, n, out);
}

}  // namespace pray
#endif  // HWY_ONCE
#endif  // PRAY_WITH_HWY
