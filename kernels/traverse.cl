/* kernels/traverse.cl — ray traversal of a batch of tiles: one work-item per
 * pixel sorts its entry list near to far (depth, then face code: the same
 * order as the host's projection), walks the mesh and integrates
 * (pray_trace_ray, kernels/shared/traverse.h) and writes premultiplied RGBA,
 * its cost (steps, path length), status and first entry face, and the
 * integrator's piece counts per work-group.  Entries come in
 * fixed slots (capacity > 0) or per-pixel lists (project.cl).  Every loop is bounded: the
 * entry list by its length, the walk by step_cap (a lost ray, never a hang).
 * pray_traverse_lanes (below) does the same for 8 pixels per work-item, the
 * common step as vector code; the host picks it on CPU devices for float, the
 * watertight walk and the constant or auto integrator. */
/* The prelude first, then the types, then the maths. */
/* clang-format off */
#include "shared/cl_prelude.h"
#include "shared/types.h"
#include "shared/math.h"
/* clang-format on */

#define PRAY_GROUP 64 /* pixels per work-group: kLocal of the host (opencl_backend.cpp) */
/* piece_counts per work-group: cheap pieces, exact pieces, the largest pixel
 * error bound (the bits of a float >= 0, whose order is the uints' order) */
#define PRAY_GROUP_COUNTS 3

inline void pray_group_error_max(__global uint* piece_counts, float err) {
  atomic_max(&piece_counts[PRAY_GROUP_COUNTS * get_group_id(0) + 2], as_uint(fmax(err, 0.0f)));
}

/* The camera's lens (kernels/shared/lens.h), as the kernels' arguments give it. */
inline PRAY_FN(PrayLens) pray_kernel_lens(int perspective, PRAY_REAL origin_x, PRAY_REAL origin_y,
                                          PRAY_REAL inv_focal, PRAY_REAL depth_scale) {
  PRAY_FN(PrayLens) lens;
  lens.perspective = perspective;
  lens.origin_x = origin_x;
  lens.origin_y = origin_y;
  lens.inv_focal = inv_focal;
  lens.depth_scale = depth_scale;
  return lens;
}

/* The integrators' parameters, as the kernels' arguments give them. */
inline PRAY_FN(PrayOptics)
    pray_kernel_optics(__global const float* tf, int tf_n, int integrator, int substeps,
                       PRAY_REAL tolerance, __global const float* table, int table_n) {
  PRAY_FN(PrayOptics) optics;
  optics.tf = tf;
  optics.tf_n = tf_n;
  optics.integrator = integrator;
  optics.substeps = substeps;
  optics.tolerance = tolerance;
  optics.table = table;
  optics.table_n = table_n;
  return optics;
}

/* The entries of batch pixel p, [*begin, *end) of entry_face / entry_depth:
 * fixed slots (pray_fill_slots; offsets holds the counts) or per-pixel lists
 * (CSR). */
inline void pray_pixel_entries(__global const int* offsets, int capacity, int p, int* begin,
                               int* end) {
  if (capacity > 0) {
    *begin = p * capacity;
    *end = *begin + min(offsets[p], capacity);
  } else {
    *begin = offsets[p];
    *end = offsets[p + 1];
  }
}

/* Insertion sort of a pixel's entries: depth descending (near first), then
 * face code -- the host's order (projection.cpp). */
inline void pray_sort_entries(__global int* entry_face, __global PRAY_REAL* entry_depth, int begin,
                              int end) {
  int a;
  for (a = begin + 1; a < end; ++a) {
    PRAY_REAL d = entry_depth[a];
    int f = entry_face[a], b = a - 1;
    while (b >= begin && (entry_depth[b] < d || (entry_depth[b] == d && entry_face[b] > f))) {
      entry_depth[b + 1] = entry_depth[b];
      entry_face[b + 1] = entry_face[b];
      --b;
    }
    entry_depth[b + 1] = d;
    entry_face[b + 1] = f;
  }
}

__kernel __attribute__((reqd_work_group_size(PRAY_GROUP, 1, 1))) void pray_traverse(
    __global const PrayTet* tets, __global const PRAY_REAL* sv, __global const float* tf, int tf_n,
    int integrator, int substeps, PRAY_REAL tolerance, __global const float* table, int table_n,
    int traversal, PRAY_REAL cutoff, int step_cap, __global const int4* tile_rect,
    __global const int* tile_base, __global const int* group_tile, int n_pixels, int height,
    __global const int* offsets, __global int* entry_face, __global PRAY_REAL* entry_depth,
    __global float* out_rgba, __global uint* out_steps, __global float* out_path,
    __global uchar* out_status, __global int* out_entry, __global uint* piece_counts, int capacity,
    __global const float* cell_s, int perspective, PRAY_REAL lens_origin_x, PRAY_REAL lens_origin_y,
    PRAY_REAL lens_inv_focal, PRAY_REAL lens_depth_scale, __global int* out_last_entry,
    __global float* out_path_before_last) {
  int p = get_global_id(0);
  int t, local_index, w, col, row, begin, end, steps = 0, last_entry = 0;
  int4 r;
  unsigned status = 0;
  PRAY_REAL path = 0, path_before_last = 0;
  PRAY_FN(PrayAccum) acc = PRAY_FN(pray_accum_init)();
  const PRAY_FN(PrayOptics) optics =
      pray_kernel_optics(tf, tf_n, integrator, substeps, tolerance, table, table_n);
  const PRAY_FN(PrayLens) lens =
      pray_kernel_lens(perspective, lens_origin_x, lens_origin_y, lens_inv_focal, lens_depth_scale);
  if (p >= n_pixels) return;
  /* the tile holding batch pixel p: every tile starts on a work-group and is
   * padded to whole work-groups (the host's group_tile) */
  t = group_tile[get_group_id(0)];
  r = tile_rect[t];
  local_index = p - tile_base[t];
  w = r.z - r.x;
  if (local_index >= w * (r.w - r.y)) return; /* padding */
  col = r.x + local_index % w;
  row = r.y + local_index / w;
  pray_pixel_entries(offsets, capacity, p, &begin, &end);
  pray_sort_entries(entry_face, entry_depth, begin, end);
  if (end > begin)
    status = PRAY_FN(pray_trace_ray)(
        tets, sv, cell_s, entry_face + begin, end - begin, (PRAY_REAL)col + (PRAY_REAL)0.5,
        (PRAY_REAL)(height - row) - (PRAY_REAL)0.5, &optics, &lens, traversal, cutoff, step_cap,
        &acc, &steps, &path, &last_entry, &path_before_last);
  /* One pair of counters per work-group: a work-group runs on one core, so
   * its atomics never bounce a cache line between cores (one pair for the
   * whole batch cost two contended atomics per pixel); the host sums them. */
  if (integrator == PRAY_INTEGRATOR_AUTO && end > begin) {
    __global uint* counts = piece_counts + PRAY_GROUP_COUNTS * get_group_id(0);
    atomic_add(&counts[0], acc.cheap_pieces);
    atomic_add(&counts[1], acc.exact_pieces);
  }
  if ((integrator == PRAY_INTEGRATOR_AUTO || integrator == PRAY_INTEGRATOR_EXACT) && end > begin)
    pray_group_error_max(piece_counts, (float)acc.err);
  out_rgba[4 * p + 0] = (float)acc.r;
  out_rgba[4 * p + 1] = (float)acc.g;
  out_rgba[4 * p + 2] = (float)acc.b;
  out_rgba[4 * p + 3] = (float)((PRAY_REAL)1 - acc.t);
  out_steps[p] = (uint)steps;
  out_path[p] = (float)path;
  out_status[p] = (uchar)status;
  out_entry[p] = end > begin ? entry_face[begin] : -1;
  out_last_entry[p] = end > begin ? entry_face[begin + last_entry] : -1;
  out_path_before_last[p] = (float)path_before_last;
}

#ifndef PRAY_USE_DOUBLE
/* pray_traverse_lanes — the same walk with PRAY_LANES rays per work-item in
 * lock step, so that the compiler runs the common step of all of them as
 * vector code (PoCL vectorises the lane loops: gathers for the tets and
 * vertices, masks for the exit choice).  One work-item per PRAY_LANES
 * consecutive pixels of a batch, a work-group the 64 pixels of one entry of
 * group_tile.  Float, watertight traversal, the constant and auto
 * integrators; the host runs pray_traverse otherwise.
 *
 * The vector step (phase A) is pray_ray_step and, for these integrators,
 * the segment's integration when it is the common case: a consistent exit, a finite segment, one
 * transfer-function piece whose midpoint bound fits the pixel's budget or an empty segment (auto),
 * or the hinted piece (constant), e^-x in range.  It computes what they compute, in the same order,
 * so a lane it commits is bitwise where the scalar code would be.  A step whose walk is the common
 * case but whose segment is not (a crossing of a control point, a slower rung, e^-x out
 * of range) is committed and phase B integrates its segment with pray_integrate_segment; any other
 * step (an inconsistent exit, a non-finite segment, the step cap)
 * leaves the lane untouched and phase B redoes it with pray_ray_step and
 * pray_integrate_segment themselves.  Phase B also moves rays to their next
 * entry face and finishes them, as pray_trace_ray does.  Phase A restates pray_ray_step's rules,
 * and the interpolation and compositing it uses, in select form (no branch, so that the loop
 * vectorises); Stability.VectorLanesGiveWhatOneRayPerWorkItemGives holds the two to bitwise the
 * same images, steps, statuses and piece counts on the stability suite.  `traversal` and `cell_s`
 * are unused (the host runs pray_traverse for cell data): the arguments are pray_traverse's, so the
 * host sets them once for either kernel. */
#define PRAY_LANES 8

/* A lane's ray to and from a PrayRay, for the scalar functions. */
#define PRAY_LANE_FROM_RAY(L, RAY)                                          \
  do {                                                                      \
    tet[L] = (RAY).tet, face[L] = (RAY).face;                               \
    id0[L] = (RAY).id[0], id1[L] = (RAY).id[1], id2[L] = (RAY).id[2];       \
    ux0[L] = (RAY).ux[0], ux1[L] = (RAY).ux[1], ux2[L] = (RAY).ux[2];       \
    uy0[L] = (RAY).uy[0], uy1[L] = (RAY).uy[1], uy2[L] = (RAY).uy[2];       \
    z0[L] = (RAY).z[0], z1[L] = (RAY).z[1], z2[L] = (RAY).z[2];             \
    s0[L] = (RAY).s[0], s1[L] = (RAY).s[1], s2[L] = (RAY).s[2];             \
    lam0[L] = (RAY).lam[0], lam1[L] = (RAY).lam[1], lam2[L] = (RAY).lam[2]; \
    z_in[L] = (RAY).z_in, s_in[L] = (RAY).s_in;                             \
  } while (0)
#define PRAY_RAY_FROM_LANE(RAY, L)                                          \
  do {                                                                      \
    (RAY).tet = tet[L], (RAY).face = face[L];                               \
    (RAY).id[0] = id0[L], (RAY).id[1] = id1[L], (RAY).id[2] = id2[L];       \
    (RAY).ux[0] = ux0[L], (RAY).ux[1] = ux1[L], (RAY).ux[2] = ux2[L];       \
    (RAY).uy[0] = uy0[L], (RAY).uy[1] = uy1[L], (RAY).uy[2] = uy2[L];       \
    (RAY).z[0] = z0[L], (RAY).z[1] = z1[L], (RAY).z[2] = z2[L];             \
    (RAY).s[0] = s0[L], (RAY).s[1] = s1[L], (RAY).s[2] = s2[L];             \
    (RAY).lam[0] = lam0[L], (RAY).lam[1] = lam1[L], (RAY).lam[2] = lam2[L]; \
    (RAY).z_in = z_in[L], (RAY).s_in = s_in[L];                             \
  } while (0)

/* Lane L enters the mesh at its entry entry[L] (pray_ray_enter).  The entry
 * scalar's piece becomes the hint, so that the first step finds it in phase A
 * (a hint never changes a result: a lookup returns the piece that holds the
 * scalar, pray_tf_piece_from). */
#define PRAY_LANE_ENTER(L)                                                                  \
  do {                                                                                      \
    PRAY_FN(PrayRay) entered;                                                               \
    PRAY_FN(pray_ray_enter)(&entered, tets, sv, entry_face[entry[L]], px[L], py[L]);        \
    PRAY_LANE_FROM_RAY(L, entered);                                                         \
    last_piece[L] = PRAY_FN(pray_tf_piece_from)(                                            \
        tf, tf_n, perspective ? entered.s_in / entered.z_in : entered.s_in, last_piece[L]); \
  } while (0)

__kernel __attribute__((reqd_work_group_size(PRAY_GROUP / PRAY_LANES, 1, 1))) void
pray_traverse_lanes(__global const PrayTet* tets, __global const float* sv,
                    __global const float* tf, int tf_n, int integrator, int substeps,
                    float tolerance, __global const float* table, int table_n, int traversal,
                    float cutoff, int step_cap, __global const int4* tile_rect,
                    __global const int* tile_base, __global const int* group_tile, int n_pixels,
                    int height, __global const int* offsets, __global int* entry_face,
                    __global float* entry_depth, __global float* out_rgba, __global uint* out_steps,
                    __global float* out_path, __global uchar* out_status, __global int* out_entry,
                    __global uint* piece_counts, int capacity, __global const float* cell_s,
                    int perspective, float lens_origin_x, float lens_origin_y, float lens_inv_focal,
                    float lens_depth_scale, __global int* out_last_entry,
                    __global float* out_path_before_last) {
  /* lane state: the ray (PrayRay), the accumulator (PrayAccum), the counters */
  int tet[PRAY_LANES], face[PRAY_LANES], id0[PRAY_LANES], id1[PRAY_LANES], id2[PRAY_LANES];
  float ux0[PRAY_LANES], ux1[PRAY_LANES], ux2[PRAY_LANES], uy0[PRAY_LANES], uy1[PRAY_LANES],
      uy2[PRAY_LANES], z0[PRAY_LANES], z1[PRAY_LANES], z2[PRAY_LANES], s0[PRAY_LANES],
      s1[PRAY_LANES], s2[PRAY_LANES], lam0[PRAY_LANES], lam1[PRAY_LANES], lam2[PRAY_LANES],
      z_in[PRAY_LANES], s_in[PRAY_LANES];
  float ar[PRAY_LANES], ag[PRAY_LANES], ab[PRAY_LANES], at[PRAY_LANES], last_s[PRAY_LANES];
  int last_piece[PRAY_LANES], has_last[PRAY_LANES];
  uint cheap[PRAY_LANES], exact[PRAY_LANES];
  float aerr[PRAY_LANES];
  float px[PRAY_LANES], py[PRAY_LANES], path[PRAY_LANES];
  float path_before[PRAY_LANES]; /* the path walked before the current entry */
  int steps[PRAY_LANES], status[PRAY_LANES], entry[PRAY_LANES], stop[PRAY_LANES];
  int active[PRAY_LANES], redo[PRAY_LANES], outcome[PRAY_LANES];
  float seg_len[PRAY_LANES], seg_from[PRAY_LANES]; /* redo 2's segment: to s_in, committed */
  float ray_scale[PRAY_LANES]; /* perspective: pray_lens_ray_scale of the lane's pixel */
  const int base = get_global_id(0) * PRAY_LANES;
  const int t = group_tile[get_group_id(0)];
  const int4 r = tile_rect[t];
  const int w = r.z - r.x, tile_pixels = w * (r.w - r.y);
  const int adaptive = integrator == PRAY_INTEGRATOR_AUTO;
  const PRAY_FN(PrayOptics) optics =
      pray_kernel_optics(tf, tf_n, integrator, substeps, tolerance, table, table_n);
  int l, any;
  uint group_cheap = 0, group_exact = 0;
  float group_err = 0.0f;
  const PRAY_FN(PrayLens) lens =
      pray_kernel_lens(perspective, lens_origin_x, lens_origin_y, lens_inv_focal, lens_depth_scale);

  /* set-up: each lane's pixel, its sorted entries, its first entry */
  for (l = 0; l < PRAY_LANES; ++l) {
    const int p = base + l, local_index = p - tile_base[t];
    int begin = 0, end = 0;
    active[l] = 0;
    steps[l] = 0;
    status[l] = 0;
    path[l] = path_before[l] = 0;
    ar[l] = ag[l] = ab[l] = 0;
    at[l] = 1;
    last_s[l] = 0;
    last_piece[l] = -1;
    has_last[l] = 0;
    cheap[l] = exact[l] = 0;
    aerr[l] = 0.0f;
    entry[l] = stop[l] = 0;
    tet[l] = face[l] = id0[l] = id1[l] = id2[l] = 0;
    ux0[l] = ux1[l] = ux2[l] = uy0[l] = uy1[l] = uy2[l] = 0;
    z0[l] = z1[l] = z2[l] = s0[l] = s1[l] = s2[l] = lam0[l] = lam1[l] = lam2[l] = 0;
    z_in[l] = s_in[l] = px[l] = py[l] = 0;
    redo[l] = outcome[l] = 0;
    seg_len[l] = seg_from[l] = 0;
    ray_scale[l] = 1.0f;
    if (p >= n_pixels || local_index >= tile_pixels) continue; /* padding */
    px[l] = (float)(r.x + local_index % w) + 0.5f;
    py[l] = (float)(height - (r.y + local_index / w)) - 0.5f;
    if (perspective) ray_scale[l] = PRAY_FN(pray_lens_ray_scale)(&lens, px[l], py[l]);
    pray_pixel_entries(offsets, capacity, p, &begin, &end);
    pray_sort_entries(entry_face, entry_depth, begin, end);
    entry[l] = begin;
    stop[l] = end;
    if (end > begin) {
      PRAY_LANE_ENTER(l);
      status[l] = PRAY_RAY_ENTERED;
      active[l] = 1;
    }
  }

  for (;;) {
    any = 0;
    for (l = 0; l < PRAY_LANES; ++l) any |= active[l];
    if (!any) break;
    /* phase A: one step of every lane, committed where it is the common case */
    for (l = 0; l < PRAY_LANES; ++l) {
      /* every lane value loaded once, unconditionally: a load chosen by a
       * condition is a pointer select the vectoriser cannot bound */
      const int on = active[l], i0 = id0[l], i1 = id1[l], i2 = id2[l];
      const float l0 = lam0[l], l1 = lam1[l], l2 = lam2[l], zi = z_in[l], si = s_in[l];
      const float x0 = ux0[l], x1 = ux1[l], x2 = ux2[l], y0 = uy0[l], y1 = uy1[l], y2 = uy2[l];
      const float oz0 = z0[l], oz1 = z1[l], oz2 = z2[l], os0 = s0[l], os1 = s1[l], os2 = s2[l];
      __global const PrayTet* T = tets + (on ? tet[l] : 0);
      const int d = T->v[face[l] & 3];
      __global const float* q = sv + 4 * (long)d;
      const float dx = q[0] - px[l], dy = q[1] - py[l], dz = q[2], ds = q[3];
      const float ua = PRAY_FN(pray_edge_value_untied)(d, dx, dy, i0, x0, y0);
      const float ub = PRAY_FN(pray_edge_value_untied)(d, dx, dy, i1, x1, y1);
      const float uc = PRAY_FN(pray_edge_value_untied)(d, dx, dy, i2, x2, y2);
      /* pray_edge_value: a tie by the perturbation (views along the grid's
       * axes tie on every step) */
      const float sa = ua != 0.0f ? ua : PRAY_FN(pray_edge_tie)(d, dx, dy, dz, i0, x0, y0, oz0);
      const float sb = ub != 0.0f ? ub : PRAY_FN(pray_edge_tie)(d, dx, dy, dz, i1, x1, y1, oz1);
      const float sc = uc != 0.0f ? uc : PRAY_FN(pray_edge_tie)(d, dx, dy, dz, i2, x2, y2, oz2);
      const int la = !signbit(sa), lb = !signbit(sb), lc = !signbit(sc);
      const int r0 = lb && !lc, r1 = !r0 && lc && !la, r2 = !r0 && !r1 && la && !lb;
      /* pray_ray_step's weights and the exit face's slots */
      const float w0 = r0 ? l0 : (r1 ? sc : -sb);
      const float w1 = r0 ? -sc : (r1 ? l1 : sa);
      const float w2 = r0 ? sb : (r1 ? -sa : l2);
      const float nz0 = r0 ? dz : oz0, nz1 = r1 ? dz : oz1, nz2 = r2 ? dz : oz2;
      const float ns0 = r0 ? ds : os0, ns1 = r1 ? ds : os1, ns2 = r2 ? ds : os2;
      const int gone = r0 ? i0 : (r1 ? i1 : i2);
      /* pray_interpolate */
      const float sum = w0 + w1 + w2;
      const float inv = 1.0f / sum;
      const float zo = sum > 0.0f ? (w0 * nz0 + w1 * nz1 + w2 * nz2) * inv : zi;
      const float so = sum > 0.0f ? (w0 * ns0 + w1 * ns1 + w2 * ns2) * inv : si;
      const float screen_len = fmax(zi - zo, 0.0f);
      /* the segment [sf, sg] of length len: the screen's, or (perspective)
       * the eye space's, as pray_lens_segment computes it */
      const float len = perspective ? ray_scale[l] * (screen_len / (zi * zo)) : screen_len;
      const float sf = perspective ? si / zi : si, sg = perspective ? so / zo : so;
      const int k = T->v[0] == gone ? 0 : (T->v[1] == gone ? 1 : (T->v[2] == gone ? 2 : 3));
      const int nb = T->n[k];
      const float acc_t = at[l], acc_err = aerr[l];
      const int piece = last_piece[l], cached = has_last[l], cur_steps = steps[l];
      const float cached_s = last_s[l];
      const int hint = piece < -1 ? -1 : (piece >= tf_n ? tf_n - 1 : piece);
      __global const float* rec = PRAY_FN(pray_tf_record)(tf, tf_n, hint);
      const float sm = 0.5f * (sf + sg);
      const PRAY_FN(PrayRgba) m = PRAY_FN(pray_tf_record_value)(rec, sm);
      const float dsc = fabs(sg - sf);
      const float dc = rec[PRAY_TF_COLOUR_SLOPE] * dsc;
      const float da = fabs(rec[PRAY_TF_SLOPE + 3]) * dsc;
      const float moment = PRAY_FN(pray_midpoint_moment)(len, da, m.a);
      const float tau = m.a * len;
      const int in_range = tau <= 87.0f && tau >= -88.0f;
      const float keep = PRAY_FN(pray_exp_neg_core)(in_range ? tau : 0.0f);
      const float lo = rec[PRAY_TF_LO], hi = rec[PRAY_TF_HI];
      const float wt = acc_t * (1.0f - keep);
      const float t_new = acc_t * keep;
      const float spent = acc_err + acc_t * dc * fmin(0.5f, moment); /* pray_record_piece */
      /* all conditions evaluated (no short cut: every load unconditional):
       * the walk's common case, then the segment's */
      const int walk_ok =
          on & (cur_steps < step_cap) & (r0 | r1 | r2) & isfinite(len) & isfinite(sg);
      /* auto (pray_integrate_pieces): nothing for an empty segment, else the
       * hinted piece holds both ends (pray_piece_cached finds that piece for
       * s_in, from the cache or the hint) and the midpoint bound fits the
       * pixel's budget (pray_within_budget); constant: the hinted piece holds the mid-scalar */
      const int empty = !(len > 0.0f); /* pray_integrate_pieces does nothing */
      const int piece_ok = adaptive ? empty | ((lo <= sf) & (sf < hi) & (lo <= sg) & (sg < hi) &
                                               (spent <= tolerance * (1.0f - 0.5f * t_new)))
                                    : (lo <= sm) & (sm < hi);
      const int seg_ok = in_range & (hint == piece) & piece_ok;
      const int ok = walk_ok & seg_ok;
      /* phase B: 1 redoes the whole step, 2 only integrates the segment */
      redo[l] = !on ? 0 : (!walk_ok ? 1 : (!seg_ok ? 2 : 0));
      outcome[l] = !walk_ok ? 0 : (ok && t_new <= cutoff ? 2 : (nb < 0 ? 1 : 0));
      seg_len[l] = len;
      seg_from[l] = sf;
      /* commit (stores of every lane, the old value where not taken: no masks):
       * the walk where walk_ok, the accumulator where ok */
      id0[l] = walk_ok && r0 ? d : i0;
      id1[l] = walk_ok && r1 ? d : i1;
      id2[l] = walk_ok && r2 ? d : i2;
      ux0[l] = walk_ok && r0 ? dx : x0;
      ux1[l] = walk_ok && r1 ? dx : x1;
      ux2[l] = walk_ok && r2 ? dx : x2;
      uy0[l] = walk_ok && r0 ? dy : y0;
      uy1[l] = walk_ok && r1 ? dy : y1;
      uy2[l] = walk_ok && r2 ? dy : y2;
      z0[l] = walk_ok ? nz0 : oz0;
      z1[l] = walk_ok ? nz1 : oz1;
      z2[l] = walk_ok ? nz2 : oz2;
      s0[l] = walk_ok ? ns0 : os0;
      s1[l] = walk_ok ? ns1 : os1;
      s2[l] = walk_ok ? ns2 : os2;
      lam0[l] = walk_ok ? w0 : l0;
      lam1[l] = walk_ok ? w1 : l1;
      lam2[l] = walk_ok ? w2 : l2;
      z_in[l] = walk_ok ? zo : zi;
      s_in[l] = walk_ok ? so : si;
      tet[l] = walk_ok && nb >= 0 ? nb >> 2 : tet[l];
      face[l] = walk_ok && nb >= 0 ? nb & 3 : face[l];
      steps[l] = walk_ok ? cur_steps + 1 : cur_steps;
      path[l] = walk_ok ? path[l] + len : path[l];
      ar[l] = ok ? ar[l] + wt * m.r : ar[l];
      ag[l] = ok ? ag[l] + wt * m.g : ag[l];
      ab[l] = ok ? ab[l] + wt * m.b : ab[l];
      at[l] = ok ? t_new : acc_t;
      aerr[l] = ok && adaptive && !empty ? spent : acc_err;
      last_s[l] = ok && adaptive && !empty ? sg : cached_s;
      has_last[l] = ok && adaptive && !empty ? 1 : cached;
      cheap[l] += ok && adaptive && !empty ? 1u : 0u;
    }
    /* phase B: the other steps, next entries and finished rays, lane by lane */
    for (l = 0; l < PRAY_LANES; ++l) {
      int done = 0, exited = outcome[l] == 1;
      if (!active[l]) continue;
      if (outcome[l] == 2) {
        aerr[l] += at[l]; /* pray_trace_ray's cut-off */
        status[l] |= PRAY_RAY_TERMINATED;
        done = 1;
      } else if (redo[l]) {
        /* one iteration of pray_trace_ray's loop: redo 1 walks the step here,
         * redo 2 had it committed by phase A; both integrate the segment */
        float len = seg_len[l], sa = seg_from[l],
              sb = perspective ? s_in[l] / z_in[l] : s_in[l]; /* lens.h: s from s w */
        if (redo[l] == 1) {
          PRAY_FN(PrayRay) ray;
          int degenerate = 0, where;
          PRAY_RAY_FROM_LANE(ray, l);
          const float w0 = ray.z_in;
          if (steps[l] >= step_cap) {
            status[l] |= PRAY_RAY_LOST;
            done = 1;
          } else {
            where =
                PRAY_FN(pray_ray_step)(&ray, tets, sv, px[l], py[l], &len, &sa, &sb, &degenerate);
            steps[l] += 1;
            if (degenerate) status[l] |= PRAY_RAY_DEGENERATE;
            if (perspective) PRAY_FN(pray_lens_segment)(ray_scale[l], w0, ray.z_in, &len, &sa, &sb);
            if (!isfinite(len) || !isfinite(sb)) {
              status[l] |= PRAY_RAY_LOST;
              done = 1;
            } else {
              path[l] += len;
              exited = where == PRAY_STEP_EXITED;
            }
          }
          PRAY_LANE_FROM_RAY(l, ray);
        }
        if (!done) {
          PRAY_FN(PrayAccum) acc;
          acc.r = ar[l], acc.g = ag[l], acc.b = ab[l], acc.t = at[l];
          acc.last_s = last_s[l], acc.last_piece = last_piece[l], acc.has_last = has_last[l];
          acc.cheap_pieces = cheap[l], acc.exact_pieces = exact[l];
          acc.err = aerr[l];
          PRAY_FN(pray_integrate_segment)(&acc, &optics, len, sa, sb);
          ar[l] = acc.r, ag[l] = acc.g, ab[l] = acc.b, at[l] = acc.t;
          last_s[l] = acc.last_s, last_piece[l] = acc.last_piece, has_last[l] = acc.has_last;
          cheap[l] = acc.cheap_pieces, exact[l] = acc.exact_pieces;
          aerr[l] = acc.err;
          if (acc.t <= cutoff) {
            aerr[l] += at[l]; /* pray_trace_ray's cut-off */
            status[l] |= PRAY_RAY_TERMINATED;
            done = 1;
          }
        }
      }
      if (!done && exited) { /* the next entry face, near to far */
        if (++entry[l] < stop[l]) {
          path_before[l] = path[l];
          PRAY_LANE_ENTER(l);
        } else {
          done = 1;
        }
      }
      if (done) active[l] = 0;
    }
  }

  for (l = 0; l < PRAY_LANES; ++l) {
    const int p = base + l;
    if (p >= n_pixels || p - tile_base[t] >= tile_pixels) continue;
    out_rgba[4 * p + 0] = ar[l];
    out_rgba[4 * p + 1] = ag[l];
    out_rgba[4 * p + 2] = ab[l];
    out_rgba[4 * p + 3] = 1.0f - at[l];
    out_steps[p] = (uint)steps[l];
    out_path[p] = path[l];
    out_status[p] = (uchar)status[l];
    {
      int begin, end;
      pray_pixel_entries(offsets, capacity, p, &begin, &end);
      out_entry[p] = end > begin ? entry_face[begin] : -1;
      /* past the list once the ray left for good */
      out_last_entry[p] = end > begin ? entry_face[min(entry[l], end - 1)] : -1;
    }
    out_path_before_last[p] = path_before[l];
    group_cheap += cheap[l];
    group_exact += exact[l];
    group_err = fmax(group_err, aerr[l]);
  }
  if (adaptive && (group_cheap | group_exact)) {
    __global uint* counts = piece_counts + PRAY_GROUP_COUNTS * get_group_id(0);
    atomic_add(&counts[0], group_cheap);
    atomic_add(&counts[1], group_exact);
  }
  if (adaptive && group_err > 0.0f) pray_group_error_max(piece_counts, group_err);
}
#endif
