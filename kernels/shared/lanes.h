/* kernels/shared/lanes.h — several rays walked in the lanes of vectors, in
 * lock step: the one source of the cpu backend's lanes
 * (host/render/cpu/ray_lanes.cpp) and of the OpenCL kernel
 * pray_traverse_lanes (kernels/traverse.cl).  Float, the watertight walk, the
 * constant and auto integrators, point data; pray_trace_ray covers the rest.
 * Owns: the lane state, the vector step, a lane's scalar step, the lane loop
 * over a list of rays.  Needs math.h's float instantiation and vector.h.
 * Include (without guard) after vector.h, with PRAY_LANE_GROUPS (vectors of
 * PRAY_LANE_WIDTH lanes walked side by side) defined, and then define the
 * ray source the loop reads (pray_lane_next, pray_lane_done, below).
 *
 * The vector step (pray_lanes_step) is pray_ray_step and, for these
 * integrators, the segment's integration when it is the common case: a
 * consistent exit, a finite segment, one transfer-function piece whose
 * midpoint bound fits the pixel's budget or an empty segment (auto), or the
 * hinted piece (constant), e^-x in range.  It computes what they compute, in
 * the same IEEE operations and order (an FMA only where they write
 * PRAY_FMA), in select form, so a lane it commits is bitwise where the scalar
 * code would be.  A step whose walk is the common case but whose segment is
 * not (a crossing of a control point, a slower rung, e^-x out of range) is
 * committed, and the lane's scalar step (pray_lane_scalar) integrates its
 * segment with pray_integrate_segment; any other step (an inconsistent exit,
 * a non-finite segment, the step cap) is redone there with pray_ray_step.
 * The scalar step also moves rays to their next entry face and finishes
 * them, as pray_trace_ray does, and a finished lane takes the next ray of the
 * list at once, so no lane idles while another walks on.  Tests hold the
 * lanes to the one-ray walk bitwise (images, steps, statuses, entries, piece
 * counts): tests/unit/ray_lanes_test.cpp (every vector target of the CPU) and
 * Stability.VectorLanesGiveWhatOneRayPerWorkItemGives (the kernel). */

#define PRAY_LANES (PRAY_LANE_GROUPS * PRAY_LANE_WIDTH)

/* The lane state, structure of arrays: PrayRay, PrayAccum, the ray's
 * counters and where it is in its entry list. */
typedef struct __attribute__((aligned(64))) PrayLanes {
  int tet[PRAY_LANES], face[PRAY_LANES], id0[PRAY_LANES], id1[PRAY_LANES], id2[PRAY_LANES];
  float ux0[PRAY_LANES], ux1[PRAY_LANES], ux2[PRAY_LANES], uy0[PRAY_LANES], uy1[PRAY_LANES],
      uy2[PRAY_LANES];
  float z0[PRAY_LANES], z1[PRAY_LANES], z2[PRAY_LANES], s0[PRAY_LANES], s1[PRAY_LANES],
      s2[PRAY_LANES];
  float lam0[PRAY_LANES], lam1[PRAY_LANES], lam2[PRAY_LANES], z_in[PRAY_LANES], s_in[PRAY_LANES];
  float ar[PRAY_LANES], ag[PRAY_LANES], ab[PRAY_LANES], at[PRAY_LANES], last_s[PRAY_LANES];
  int last_piece[PRAY_LANES], has_last[PRAY_LANES];
  /* the first PRAY_TF_SLOPE_LO floats (range, origin, colour slope, value,
   * slope; tf.h) of the record of the lane's hint (last_piece clamped to
   * -1 .. n - 1), field by field: the vector step loads them as vectors,
   * where lanes in different pieces would gather them field by field.
   * Written with last_piece (pray_lane_set_piece). */
  float piece_rec[PRAY_TF_SLOPE_LO][PRAY_LANES];
  unsigned cheap[PRAY_LANES], exact[PRAY_LANES];
  float err[PRAY_LANES]; /* PrayAccum::err */
  float px[PRAY_LANES], py[PRAY_LANES], path[PRAY_LANES];
  float path_before[PRAY_LANES]; /* the path walked before the current entry */
  int steps[PRAY_LANES], status[PRAY_LANES], active[PRAY_LANES];
  /* the vector step's verdict: redo 1 = the whole step in scalar code, 2 =
   * only the segment (committed walk); outcome 1 = exited the mesh, 2 =
   * terminated */
  int redo[PRAY_LANES], outcome[PRAY_LANES];
  float seg_len[PRAY_LANES], seg_from[PRAY_LANES];
  float ray_scale[PRAY_LANES]; /* perspective: pray_lens_ray_scale of the lane's pixel */
  /* the tet and entry face before the vector step (it commits them before it
   * knows whether the segment is finite: the scalar step restores them for
   * redo 1) */
  int prev_tet[PRAY_LANES], prev_face[PRAY_LANES];
  /* not read by the vector step: the ray's id in the list, its entry faces
   * (sorted near to far), their count and the one it walks from */
  int ray[PRAY_LANES], count[PRAY_LANES], entry[PRAY_LANES];
  PRAY_GLOBAL const int* entries[PRAY_LANES];
} PrayLanes;

/* What the lanes read of a frame. */
typedef struct PrayLaneFrame {
  PRAY_GLOBAL const PrayTet* tets;
  PRAY_GLOBAL const float* sv;
  PrayOptics_f optics;
  PrayLens_f lens;
  float cutoff;
  int step_cap;
} PrayLaneFrame;

PRAY_INLINE PrayLaneFrame pray_lane_frame(PRAY_GLOBAL const PrayTet* tets,
                                          PRAY_GLOBAL const float* sv, PRAY_GLOBAL const float* tf,
                                          const PrayTraverseParams_f* params) {
  PrayLaneFrame f;
  f.tets = tets;
  f.sv = sv;
  f.optics = pray_params_optics_f(params, tf, 0); /* no table: not preintegrated */
  f.lens = pray_params_lens_f(params);
  f.cutoff = params->cutoff;
  f.step_cap = params->step_cap;
  return f;
}

/* The ray source of the lane loop, defined by the including file after this
 * header.  pray_lane_next: the next ray of the list that enters the mesh, its
 * id (>= 0), its entry faces sorted near to far (count > 0) and its pixel
 * centre; -1 when the list is done.  pray_lane_done: ray st->ray[l] is
 * finished, its results are lane l's (pray_lane_last_entry, st->ar, ...). */
typedef struct PrayLaneSource PrayLaneSource;
PRAY_INLINE int pray_lane_next(PrayLaneSource* src, PRAY_GLOBAL const int** entries, int* count,
                               float* px, float* py);
PRAY_INLINE void pray_lane_done(PrayLaneSource* src, const PrayLanes* st, int l);

/* The index in its list of the last entry lane l's ray took (past the list
 * once it left for good). */
PRAY_INLINE int pray_lane_last_entry(const PrayLanes* st, int l) {
  return st->entry[l] < st->count[l] - 1 ? st->entry[l] : st->count[l] - 1;
}

/* ---- the lanes' scalar code: a lane to and from a PrayRay, entry, start,
 * the scalar step ---- */

PRAY_INLINE void pray_lane_from_ray(PrayLanes* st, int l, const PrayRay_f* r) {
  st->tet[l] = r->tet, st->face[l] = r->face;
  st->id0[l] = r->id[0], st->id1[l] = r->id[1], st->id2[l] = r->id[2];
  st->ux0[l] = r->ux[0], st->ux1[l] = r->ux[1], st->ux2[l] = r->ux[2];
  st->uy0[l] = r->uy[0], st->uy1[l] = r->uy[1], st->uy2[l] = r->uy[2];
  st->z0[l] = r->z[0], st->z1[l] = r->z[1], st->z2[l] = r->z[2];
  st->s0[l] = r->s[0], st->s1[l] = r->s[1], st->s2[l] = r->s[2];
  st->lam0[l] = r->lam[0], st->lam1[l] = r->lam[1], st->lam2[l] = r->lam[2];
  st->z_in[l] = r->z_in, st->s_in[l] = r->s_in;
}

PRAY_INLINE void pray_ray_from_lane(const PrayLanes* st, int l, PrayRay_f* r) {
  r->tet = st->tet[l], r->face = st->face[l];
  r->id[0] = st->id0[l], r->id[1] = st->id1[l], r->id[2] = st->id2[l];
  r->ux[0] = st->ux0[l], r->ux[1] = st->ux1[l], r->ux[2] = st->ux2[l];
  r->uy[0] = st->uy0[l], r->uy[1] = st->uy1[l], r->uy[2] = st->uy2[l];
  r->z[0] = st->z0[l], r->z[1] = st->z1[l], r->z[2] = st->z2[l];
  r->s[0] = st->s0[l], r->s[1] = st->s1[l], r->s[2] = st->s2[l];
  r->lam[0] = st->lam0[l], r->lam[1] = st->lam1[l], r->lam[2] = st->lam2[l];
  r->z_in = st->z_in[l], r->s_in = st->s_in[l];
}

/* Lane l's piece (last_piece) becomes k, and piece_rec the record of its
 * hint. */
PRAY_INLINE void pray_lane_set_piece(PrayLanes* st, int l, const PrayLaneFrame* f, int k) {
  const int n = f->optics.tf_n;
  PRAY_GLOBAL const float* rec =
      pray_tf_record_f(f->optics.tf, n, k < -1 ? -1 : (k > n - 1 ? n - 1 : k));
  int i;
  st->last_piece[l] = k;
  for (i = 0; i < PRAY_TF_SLOPE_LO; ++i) st->piece_rec[i][l] = rec[i];
}

/* Lane l enters the mesh at its entry st->entry[l] (pray_ray_enter).  The
 * entry scalar's piece becomes the hint, so that the first step finds it in
 * the vector step (a hint never changes a result: a lookup returns the piece
 * that holds the scalar, pray_tf_piece_from). */
PRAY_INLINE void pray_lane_enter(PrayLanes* st, int l, const PrayLaneFrame* f) {
  PrayRay_f r;
  float s_in;
  pray_ray_enter_f(&r, f->tets, f->sv, st->entries[l][st->entry[l]], st->px[l], st->py[l]);
  pray_lane_from_ray(st, l, &r);
  /* perspective: the entry point carries s w (lens.h); the hint is of s */
  s_in = f->lens.perspective ? r.s_in / r.z_in : r.s_in;
  pray_lane_set_piece(st, l, f,
                      pray_tf_piece_from_f(f->optics.tf, f->optics.tf_n, s_in, st->last_piece[l]));
}

/* A lane with nothing to walk: every field a harmless value for the vector
 * step (tet 0 is read, nothing is committed). */
PRAY_INLINE void pray_lane_idle(PrayLanes* st, int l) {
  int i;
  st->active[l] = 0;
  st->tet[l] = st->face[l] = st->id0[l] = st->id1[l] = st->id2[l] = 0;
  st->ux0[l] = st->ux1[l] = st->ux2[l] = st->uy0[l] = st->uy1[l] = st->uy2[l] = 0;
  st->z0[l] = st->z1[l] = st->z2[l] = st->s0[l] = st->s1[l] = st->s2[l] = 0;
  st->lam0[l] = st->lam1[l] = st->lam2[l] = st->z_in[l] = st->s_in[l] = 0;
  st->ar[l] = st->ag[l] = st->ab[l] = 0;
  st->at[l] = 1;
  st->last_s[l] = 0;
  st->last_piece[l] = -1;
  for (i = 0; i < PRAY_TF_SLOPE_LO; ++i) st->piece_rec[i][l] = 0;
  st->has_last[l] = 0;
  st->cheap[l] = st->exact[l] = 0;
  st->err[l] = 0;
  st->px[l] = st->py[l] = st->path[l] = st->path_before[l] = 0;
  st->ray_scale[l] = 1;
  st->steps[l] = st->status[l] = 0;
  st->redo[l] = st->outcome[l] = 0;
  st->seg_len[l] = st->seg_from[l] = 0;
  st->prev_tet[l] = st->prev_face[l] = 0;
  st->ray[l] = -1;
  st->count[l] = st->entry[l] = 0;
  st->entries[l] = 0;
}

/* Lane l starts ray `id` (pray_trace_ray's set-up): nothing walked yet, at
 * its first entry. */
PRAY_INLINE void pray_lane_start(PrayLanes* st, int l, const PrayLaneFrame* f, int id,
                                 PRAY_GLOBAL const int* entries, int count, float px, float py) {
  pray_lane_idle(st, l);
  st->ray[l] = id;
  st->entries[l] = entries;
  st->count[l] = count;
  st->status[l] = PRAY_RAY_ENTERED;
  st->px[l] = px;
  st->py[l] = py;
  st->ray_scale[l] = f->lens.perspective ? pray_lens_ray_scale_f(&f->lens, px, py) : 1.0f;
  st->active[l] = 1;
  pray_lane_enter(st, l, f);
}

/* The scalar step of lane l (one iteration of pray_trace_ray's loop, where
 * the vector step left it): redo 1 walks the step here, redo 2 had it
 * committed; both integrate the segment.  Then the next entry, or the end of
 * the ray.  Returns whether the ray is finished. */
PRAY_INLINE int pray_lane_scalar(PrayLanes* st, int l, const PrayLaneFrame* f) {
  int done = 0, exited = st->outcome[l] == 1;
  if (st->outcome[l] == 2) {
    st->err[l] += st->at[l]; /* pray_trace_ray's cut-off */
    st->status[l] |= PRAY_RAY_TERMINATED;
    done = 1;
  } else if (st->redo[l]) {
    /* a committed walk: the segment as the vector step left it (perspective:
     * its end scalar from the committed s w and depth, lens.h) */
    float len = st->seg_len[l], sa = st->seg_from[l],
          sb = f->lens.perspective ? st->s_in[l] / st->z_in[l] : st->s_in[l];
    if (st->redo[l] == 1) {
      PrayRay_f r;
      st->tet[l] = st->prev_tet[l], st->face[l] = st->prev_face[l];
      pray_ray_from_lane(st, l, &r);
      if (st->steps[l] >= f->step_cap) {
        st->status[l] |= PRAY_RAY_LOST;
        done = 1;
      } else {
        int degenerate = 0, where;
        const float w0 = r.z_in;
        where =
            pray_ray_step_f(&r, f->tets, f->sv, st->px[l], st->py[l], &len, &sa, &sb, &degenerate);
        st->steps[l] += 1;
        if (degenerate) st->status[l] |= PRAY_RAY_DEGENERATE;
        if (f->lens.perspective) pray_lens_segment_f(st->ray_scale[l], w0, r.z_in, &len, &sa, &sb);
        if (!PRAY_ISFINITE(len) || !PRAY_ISFINITE(sb)) {
          st->status[l] |= PRAY_RAY_LOST;
          done = 1;
        } else {
          st->path[l] += len;
          exited = where == PRAY_STEP_EXITED;
        }
      }
      pray_lane_from_ray(st, l, &r);
    }
    if (!done) {
      PrayAccum_f acc;
      acc.r = st->ar[l], acc.g = st->ag[l], acc.b = st->ab[l], acc.t = st->at[l];
      acc.last_s = st->last_s[l], acc.last_piece = st->last_piece[l];
      acc.has_last = st->has_last[l];
      acc.cheap_pieces = st->cheap[l], acc.exact_pieces = st->exact[l];
      acc.err = st->err[l];
      pray_integrate_segment_f(&acc, &f->optics, len, sa, sb);
      st->ar[l] = acc.r, st->ag[l] = acc.g, st->ab[l] = acc.b, st->at[l] = acc.t;
      st->last_s[l] = acc.last_s;
      pray_lane_set_piece(st, l, f, acc.last_piece);
      st->has_last[l] = acc.has_last;
      st->cheap[l] = acc.cheap_pieces, st->exact[l] = acc.exact_pieces;
      st->err[l] = acc.err;
      if (acc.t <= f->cutoff) {
        st->err[l] += acc.t; /* pray_trace_ray's cut-off */
        st->status[l] |= PRAY_RAY_TERMINATED;
        done = 1;
      }
    }
  }
  if (!done && exited) { /* the next entry face, near to far */
    if (++st->entry[l] < st->count[l]) {
      st->path_before[l] = st->path[l];
      pray_lane_enter(st, l, f);
    } else {
      done = 1;
    }
  }
  return done;
}

/* ---- the vector step: the scalar functions it restates, lane by lane ---- */

/* fabs, isfinite and signbit by the bits: exact, and one spelling for both
 * languages. */
PRAY_HOT pray_vf pray_lanes_abs(pray_vf v) {
  return pray_vas_f(pray_vas_i(v) & 0x7fffffff);
}
PRAY_HOT pray_vm pray_lanes_finite(pray_vf v) {
  return (pray_vas_i(v) & 0x7fffffff) < 0x7f800000;
}
PRAY_HOT pray_vm pray_lanes_is_left(pray_vf v) { /* pray_is_left: !signbit */
  return pray_vas_i(v) >= 0;
}

/* pray_host_fmin / fmax with their NaN rule (a NaN b yields a). */
PRAY_HOT pray_vf pray_lanes_fmin(pray_vf a, pray_vf b) {
  return pray_vsel((a < b) | (b != b), a, b);
}
PRAY_HOT pray_vf pray_lanes_fmax(pray_vf a, pray_vf b) {
  return pray_vsel((a > b) | (b != b), a, b);
}

/* pray_edge_value_untied: Kahan's cross product of the edge from its lower id. */
PRAY_HOT pray_vf pray_lanes_edge_untied(pray_vi ia, pray_vf ax, pray_vf ay, pray_vi ib, pray_vf bx,
                                        pray_vf by) {
  const pray_vm flip = ia > ib;
  const pray_vf lx = pray_vsel(flip, bx, ax), ly = pray_vsel(flip, by, ay);
  const pray_vf hx = pray_vsel(flip, ax, bx), hy = pray_vsel(flip, ay, by);
  const pray_vf t = ly * hx;
  const pray_vf e = pray_vfma(ly, hx, -t);
  const pray_vf g = pray_vfma(lx, hy, -t);
  const pray_vf v = g - e;
  return pray_vsel(flip, -v, v);
}

/* pray_edge_tie: the perturbed sign of an exact zero, as +0 or -0. */
PRAY_HOT pray_vf pray_lanes_edge_tie(pray_vi ia, pray_vf ax, pray_vf ay, pray_vf az, pray_vi ib,
                                     pray_vf bx, pray_vf by, pray_vf bz) {
  const pray_vf zero = pray_vsplat_f(0.0f), one = pray_vsplat_f(1.0f);
  const pray_vm flip = ia > ib;
  const pray_vf lx = pray_vsel(flip, bx, ax), ly = pray_vsel(flip, by, ay);
  const pray_vf lz = pray_vsel(flip, bz, az);
  const pray_vf hx = pray_vsel(flip, ax, bx), hy = pray_vsel(flip, ay, by);
  const pray_vf hz = pray_vsel(flip, az, bz);
  const pray_vf dy = hy - ly, dx = hx - lx;
  const pray_vm lz_above = lz > hz;
  const pray_vf edge_on = pray_vsel(lz_above ^ (ly > zero), one, -one);
  const pray_vf on_axis = pray_vsel(lz_above, one, -one);
  const pray_vf side = pray_vsel(
      dy != zero, -dy, pray_vsel(dx != zero, dx, pray_vsel(ly != zero, edge_on, on_axis)));
  const pray_vf v = pray_vas_f(pray_vas_i(side) & ~0x7fffffff); /* copysign(0, side) */
  return pray_vsel(flip, -v, v);
}

/* pray_exp_neg_core, lane by lane. */
PRAY_HOT pray_vf pray_lanes_exp_neg_core(pray_vf x) {
  const pray_vf shift = pray_vsplat_f(12582912.0f);
  const pray_vf n = pray_vfma(x, pray_vsplat_f(1.44269504088896341f), shift) - shift;
  pray_vf z = pray_vfma(n, pray_vsplat_f(-0.693359375f), x);
  pray_vf z2, p;
  z = -pray_vfma(n, pray_vsplat_f(2.12194440e-4f), z);
  z2 = z * z;
  p = pray_vfma(
      pray_vfma(pray_vsplat_f(1.9875691500e-4f), z, pray_vsplat_f(1.3981999507e-3f)), z2 * z2,
      pray_vfma(pray_vfma(pray_vsplat_f(8.3334519073e-3f), z, pray_vsplat_f(4.1665795894e-2f)), z2,
                pray_vfma(pray_vsplat_f(1.6666665459e-1f), z, pray_vsplat_f(5.0000001201e-1f))));
  p = pray_vfma(p, z2, z) + 1.0f;
  return p * pray_vas_f((127 - pray_vtrunc_i(n)) << 23);
}

/* The entry face's slots of a vector of lanes (PrayRay's id, ux, uy). */
typedef struct PrayLaneSlots {
  pray_vi i0, i1, i2;
  pray_vf x0, x1, x2, y0, y1, y2;
} PrayLaneSlots;

PRAY_HOT PrayLaneSlots pray_lanes_slots(const PrayLanes* st, int o) {
  PrayLaneSlots e;
  e.i0 = pray_vload_i(st->id0 + o), e.i1 = pray_vload_i(st->id1 + o);
  e.i2 = pray_vload_i(st->id2 + o);
  e.x0 = pray_vload_f(st->ux0 + o), e.x1 = pray_vload_f(st->ux1 + o);
  e.x2 = pray_vload_f(st->ux2 + o);
  e.y0 = pray_vload_f(st->uy0 + o), e.y1 = pray_vload_f(st->uy1 + o);
  e.y2 = pray_vload_f(st->uy2 + o);
  return e;
}

/* One vector step of every lane: PRAY_LANE_GROUPS vectors side by side, each
 * stage for every vector before the next stage, so that the loads of one
 * vector wait while the other's arithmetic runs (the walk is a chain of
 * dependent loads: tet -> opposite vertex -> edge signs -> exit -> next
 * tet).  Writes redo and outcome of every lane and commits what is the
 * common case.  The next tet and entry face are committed as soon as the
 * exit is known (the next step's loads wait on nothing else); a lane whose
 * segment then proves non-finite gets them back from prev_tet and prev_face
 * in its scalar step. */
#ifdef PRAY_LANES_STEP_APART /* to count its code: the step a function of its own */
#define PRAY_LANES_STEP PRAY_OUTLINE
#else
#define PRAY_LANES_STEP PRAY_HOT
#endif
PRAY_LANES_STEP void pray_lanes_step(PrayLanes* st, const PrayLaneFrame* f, int adaptive) {
  const pray_vi izero = pray_vsplat_i(0), ione = pray_vsplat_i(1);
  const pray_vf zero = pray_vsplat_f(0.0f);
  PRAY_GLOBAL const int* tet_words = (PRAY_GLOBAL const int*)f->tets; /* 8 ints a tet */
  const int tf_n = f->optics.tf_n;
  pray_vm on[PRAY_LANE_GROUPS];
  pray_vi tet[PRAY_LANE_GROUPS], face[PRAY_LANE_GROUPS];
  pray_vi trec[PRAY_LANE_GROUPS], d[PRAY_LANE_GROUPS];
  pray_vf dx[PRAY_LANE_GROUPS], dy[PRAY_LANE_GROUPS], dz[PRAY_LANE_GROUPS], ds[PRAY_LANE_GROUPS];
  pray_vi v0[PRAY_LANE_GROUPS], v1[PRAY_LANE_GROUPS], v2[PRAY_LANE_GROUPS];
  pray_vf sa[PRAY_LANE_GROUPS], sb[PRAY_LANE_GROUPS], sc[PRAY_LANE_GROUPS];
  pray_vm r0[PRAY_LANE_GROUPS], r1[PRAY_LANE_GROUPS], r2[PRAY_LANE_GROUPS],
      exit_ok[PRAY_LANE_GROUPS];
  pray_vi nb[PRAY_LANE_GROUPS], cur_steps[PRAY_LANE_GROUPS];
  int u;
  /* stage 1: the opposite vertex of the entry face */
  PRAY_UNROLL for (u = 0; u < PRAY_LANE_GROUPS; ++u) {
    const int o = u * PRAY_LANE_WIDTH;
    on[u] = pray_vload_i(st->active + o) != izero;
    tet[u] = pray_vload_i(st->tet + o);
    face[u] = pray_vload_i(st->face + o);
    pray_vstore_i(tet[u], st->prev_tet + o);
    pray_vstore_i(face[u], st->prev_face + o);
    trec[u] = (on[u] & tet[u]) << 3; /* the tet's first word: v[4], then n[4] */
    d[u] = pray_vgather_i(tet_words, trec[u] + (face[u] & 3));
  }
  /* stage 2: its position and scalar; the tet's vertices (for the exit face) */
  PRAY_UNROLL for (u = 0; u < PRAY_LANE_GROUPS; ++u) {
    const int o = u * PRAY_LANE_WIDTH;
    const pray_vi qi = d[u] << 2;
    dx[u] = pray_vgather_f(f->sv, qi) - pray_vload_f(st->px + o);
    dy[u] = pray_vgather_f(f->sv, qi + 1) - pray_vload_f(st->py + o);
    dz[u] = pray_vgather_f(f->sv, qi + 2);
    ds[u] = pray_vgather_f(f->sv, qi + 3);
    v0[u] = pray_vgather_i(tet_words, trec[u]);
    v1[u] = pray_vgather_i(tet_words, trec[u] + 1);
    v2[u] = pray_vgather_i(tet_words, trec[u] + 2);
  }
  /* stage 3: the edge signs, the exit face (pray_ray_step's rules), the next tet */
  PRAY_UNROLL for (u = 0; u < PRAY_LANE_GROUPS; ++u) {
    const int o = u * PRAY_LANE_WIDTH;
    const PrayLaneSlots e = pray_lanes_slots(st, o);
    const pray_vf ua = pray_lanes_edge_untied(d[u], dx[u], dy[u], e.i0, e.x0, e.y0);
    const pray_vf ub = pray_lanes_edge_untied(d[u], dx[u], dy[u], e.i1, e.x1, e.y1);
    const pray_vf uc = pray_lanes_edge_untied(d[u], dx[u], dy[u], e.i2, e.x2, e.y2);
    const pray_vm tie_a = ua == zero, tie_b = ub == zero, tie_c = uc == zero;
    pray_vm la, lb, lc, move;
    pray_vi gone, k;
    sa[u] = ua, sb[u] = ub, sc[u] = uc;
    if (pray_vany(tie_a | tie_b | tie_c)) { /* pray_edge_value: views along the grid tie */
      const pray_vf oz0 = pray_vload_f(st->z0 + o), oz1 = pray_vload_f(st->z1 + o),
                    oz2 = pray_vload_f(st->z2 + o);
      sa[u] = pray_vsel(tie_a,
                        pray_lanes_edge_tie(d[u], dx[u], dy[u], dz[u], e.i0, e.x0, e.y0, oz0), ua);
      sb[u] = pray_vsel(tie_b,
                        pray_lanes_edge_tie(d[u], dx[u], dy[u], dz[u], e.i1, e.x1, e.y1, oz1), ub);
      sc[u] = pray_vsel(tie_c,
                        pray_lanes_edge_tie(d[u], dx[u], dy[u], dz[u], e.i2, e.x2, e.y2, oz2), uc);
    }
    la = pray_lanes_is_left(sa[u]), lb = pray_lanes_is_left(sb[u]);
    lc = pray_lanes_is_left(sc[u]);
    r0[u] = lb & ~lc;                    /* (d,b,c) */
    r1[u] = ~r0[u] & lc & ~la;           /* (a,d,c) */
    r2[u] = ~(r0[u] | r1[u]) & la & ~lb; /* (a,b,d) */
    gone = pray_vsel(r0[u], e.i0, pray_vsel(r1[u], e.i1, e.i2));
    /* the exit face is opposite the replaced vertex */
    k = pray_vsel(v0[u] == gone, izero,
                  pray_vsel(v1[u] == gone, ione,
                            pray_vsel(v2[u] == gone, pray_vsplat_i(2), pray_vsplat_i(3))));
    nb[u] = pray_vgather_i(tet_words, trec[u] + 4 + k);
    cur_steps[u] = pray_vload_i(st->steps + o);
    exit_ok[u] = on[u] & (cur_steps[u] < f->step_cap) & (r0[u] | r1[u] | r2[u]);
    move = ~(nb[u] < izero) & exit_ok[u];
    pray_vstore_i(pray_vsel(move, nb[u] >> 2, tet[u]), st->tet + o);
    pray_vstore_i(pray_vsel(move, nb[u] & 3, face[u]), st->face + o);
  }
  /* stage 4: the exit point, the segment and its integration, the commit */
  PRAY_UNROLL for (u = 0; u < PRAY_LANE_GROUPS; ++u) {
    const int o = u * PRAY_LANE_WIDTH;
    const PrayLaneSlots e = pray_lanes_slots(st, o);
    const pray_vf l0 = pray_vload_f(st->lam0 + o), l1 = pray_vload_f(st->lam1 + o),
                  l2 = pray_vload_f(st->lam2 + o);
    const pray_vf zi = pray_vload_f(st->z_in + o), si = pray_vload_f(st->s_in + o);
    const pray_vf oz0 = pray_vload_f(st->z0 + o), oz1 = pray_vload_f(st->z1 + o),
                  oz2 = pray_vload_f(st->z2 + o);
    const pray_vf os0 = pray_vload_f(st->s0 + o), os1 = pray_vload_f(st->s1 + o),
                  os2 = pray_vload_f(st->s2 + o);
    const pray_vm R0 = r0[u], R1 = r1[u], R2 = r2[u];
    /* pray_ray_step's weights and the exit face's slots */
    const pray_vf w0 = pray_vsel(R0, l0, pray_vsel(R1, sc[u], -sb[u]));
    const pray_vf w1 = pray_vsel(R0, -sc[u], pray_vsel(R1, l1, sa[u]));
    const pray_vf w2 = pray_vsel(R0, sb[u], pray_vsel(R1, -sa[u], l2));
    const pray_vf nz0 = pray_vsel(R0, dz[u], oz0), nz1 = pray_vsel(R1, dz[u], oz1),
                  nz2 = pray_vsel(R2, dz[u], oz2);
    const pray_vf ns0 = pray_vsel(R0, ds[u], os0), ns1 = pray_vsel(R1, ds[u], os1),
                  ns2 = pray_vsel(R2, ds[u], os2);
    /* pray_interpolate */
    const pray_vf sum = w0 + w1 + w2;
    const pray_vf inv = 1.0f / sum;
    const pray_vm pos = sum > zero;
    const pray_vf zo = pray_vsel(pos, (w0 * nz0 + w1 * nz1 + w2 * nz2) * inv, zi);
    const pray_vf so = pray_vsel(pos, (w0 * ns0 + w1 * ns1 + w2 * ns2) * inv, si);
    const pray_vf screen_len = pray_lanes_fmax(zi - zo, zero);
    const pray_vf acc_t = pray_vload_f(st->at + o);
    const pray_vi piece = pray_vload_i(st->last_piece + o);
    const pray_vi hint = pray_vsel(piece < -1, pray_vsplat_i(-1),
                                   pray_vsel(piece > tf_n - 1, pray_vsplat_i(tf_n - 1), piece));
    pray_vf len = screen_len, sf = si, sg = so;
    pray_vf lo, hi, origin, cslope, vr, vg, vb, va, dr, dg, db, dA;
    pray_vf sm, uu, mr, mg, mb, ma, dsc, dc, da, moment, tau, keep, wt, t_new, spent = zero;
    pray_vf path, ar, ag, ab;
    pray_vm in_range, walk_ok, empty, piece_ok, seg_ok, ok, w_r0, w_r1, w_r2;
    pray_vi redo, outcome;
    /* the segment [sf, sg] of length len: the screen's, or (perspective) the
     * eye space's, as pray_lens_segment computes it */
    if (f->lens.perspective) {
      len = pray_vload_f(st->ray_scale + o) * (screen_len / (zi * zo));
      sf = si / zi;
      sg = so / zo;
    }
    /* the record of each lane's hint (pray_lane_set_piece) */
    lo = pray_vload_f(st->piece_rec[PRAY_TF_LO] + o);
    hi = pray_vload_f(st->piece_rec[PRAY_TF_HI] + o);
    origin = pray_vload_f(st->piece_rec[PRAY_TF_ORIGIN] + o);
    cslope = pray_vload_f(st->piece_rec[PRAY_TF_COLOUR_SLOPE] + o);
    vr = pray_vload_f(st->piece_rec[PRAY_TF_VALUE + 0] + o);
    vg = pray_vload_f(st->piece_rec[PRAY_TF_VALUE + 1] + o);
    vb = pray_vload_f(st->piece_rec[PRAY_TF_VALUE + 2] + o);
    va = pray_vload_f(st->piece_rec[PRAY_TF_VALUE + 3] + o);
    dr = pray_vload_f(st->piece_rec[PRAY_TF_SLOPE + 0] + o);
    dg = pray_vload_f(st->piece_rec[PRAY_TF_SLOPE + 1] + o);
    db = pray_vload_f(st->piece_rec[PRAY_TF_SLOPE + 2] + o);
    dA = pray_vload_f(st->piece_rec[PRAY_TF_SLOPE + 3] + o);
    sm = 0.5f * (sf + sg);
    uu = sm - origin; /* pray_tf_record_value */
    mr = pray_vfma(uu, dr, vr), mg = pray_vfma(uu, dg, vg), mb = pray_vfma(uu, db, vb);
    ma = pray_vfma(uu, dA, va);
    dsc = pray_lanes_abs(sg - sf);
    dc = cslope * dsc;
    da = pray_lanes_abs(dA) * dsc;
    moment = len * (da + ma * ma * len) * 0.083333333333333333f; /* pray_midpoint_moment */
    tau = ma * len;
    in_range = (tau <= 87.0f) & (tau >= -88.0f);
    keep = pray_lanes_exp_neg_core(pray_vsel(in_range, tau, zero));
    wt = acc_t * (1.0f - keep);
    t_new = acc_t * keep;
    walk_ok = exit_ok[u] & pray_lanes_finite(len) & pray_lanes_finite(sg);
    empty = ~(len > zero); /* pray_integrate_pieces does nothing */
    if (adaptive) {
      /* auto (pray_integrate_pieces): the hinted piece holds both ends
       * (pray_piece_cached finds that piece for s_in, from the cache or the
       * hint) and the midpoint bound fits the pixel's budget
       * (pray_record_piece, pray_within_budget) */
      const pray_vm holds = (lo <= sf) & (sf < hi) & (lo <= sg) & (sg < hi);
      spent = pray_vload_f(st->err + o) + acc_t * dc * pray_lanes_fmin(pray_vsplat_f(0.5f), moment);
      piece_ok = empty | (holds & (spent <= f->optics.tolerance * (1.0f - 0.5f * t_new)));
    } else { /* constant: the hinted piece holds the mid-scalar */
      piece_ok = (lo <= sm) & (sm < hi);
    }
    seg_ok = in_range & (hint == piece) & piece_ok;
    ok = walk_ok & seg_ok;
    /* the scalar step: 1 redoes the whole step, 2 only integrates the segment */
    redo = on[u] & pray_vsel(walk_ok, ~seg_ok & 2, ione);
    outcome = walk_ok & pray_vsel(ok & (t_new <= f->cutoff), pray_vsplat_i(2), (nb[u] < izero) & 1);
    pray_vstore_i(redo, st->redo + o);
    pray_vstore_i(outcome, st->outcome + o);
    pray_vstore_f(len, st->seg_len + o);
    pray_vstore_f(sf, st->seg_from + o);
    /* commit: the walk where walk_ok, the accumulator where ok */
    w_r0 = walk_ok & R0, w_r1 = walk_ok & R1, w_r2 = walk_ok & R2;
    pray_vstore_i(pray_vsel(w_r0, d[u], e.i0), st->id0 + o);
    pray_vstore_i(pray_vsel(w_r1, d[u], e.i1), st->id1 + o);
    pray_vstore_i(pray_vsel(w_r2, d[u], e.i2), st->id2 + o);
    pray_vstore_f(pray_vsel(w_r0, dx[u], e.x0), st->ux0 + o);
    pray_vstore_f(pray_vsel(w_r1, dx[u], e.x1), st->ux1 + o);
    pray_vstore_f(pray_vsel(w_r2, dx[u], e.x2), st->ux2 + o);
    pray_vstore_f(pray_vsel(w_r0, dy[u], e.y0), st->uy0 + o);
    pray_vstore_f(pray_vsel(w_r1, dy[u], e.y1), st->uy1 + o);
    pray_vstore_f(pray_vsel(w_r2, dy[u], e.y2), st->uy2 + o);
    pray_vstore_f(pray_vsel(walk_ok, nz0, oz0), st->z0 + o);
    pray_vstore_f(pray_vsel(walk_ok, nz1, oz1), st->z1 + o);
    pray_vstore_f(pray_vsel(walk_ok, nz2, oz2), st->z2 + o);
    pray_vstore_f(pray_vsel(walk_ok, ns0, os0), st->s0 + o);
    pray_vstore_f(pray_vsel(walk_ok, ns1, os1), st->s1 + o);
    pray_vstore_f(pray_vsel(walk_ok, ns2, os2), st->s2 + o);
    pray_vstore_f(pray_vsel(walk_ok, w0, l0), st->lam0 + o);
    pray_vstore_f(pray_vsel(walk_ok, w1, l1), st->lam1 + o);
    pray_vstore_f(pray_vsel(walk_ok, w2, l2), st->lam2 + o);
    pray_vstore_f(pray_vsel(walk_ok, zo, zi), st->z_in + o);
    pray_vstore_f(pray_vsel(walk_ok, so, si), st->s_in + o);
    pray_vstore_i(pray_vsel(walk_ok, cur_steps[u] + 1, cur_steps[u]), st->steps + o);
    path = pray_vload_f(st->path + o);
    pray_vstore_f(pray_vsel(walk_ok, path + len, path), st->path + o);
    ar = pray_vload_f(st->ar + o), ag = pray_vload_f(st->ag + o), ab = pray_vload_f(st->ab + o);
    pray_vstore_f(pray_vsel(ok, ar + wt * mr, ar), st->ar + o);
    pray_vstore_f(pray_vsel(ok, ag + wt * mg, ag), st->ag + o);
    pray_vstore_f(pray_vsel(ok, ab + wt * mb, ab), st->ab + o);
    pray_vstore_f(pray_vsel(ok, t_new, acc_t), st->at + o);
    if (adaptive) { /* the piece cached, its bound spent, one cheap piece */
      const pray_vm cached = ok & ~empty;
      const pray_vi cheap = pray_vload_i(st->cheap + o);
      pray_vstore_f(pray_vsel(cached, sg, pray_vload_f(st->last_s + o)), st->last_s + o);
      pray_vstore_f(pray_vsel(cached, spent, pray_vload_f(st->err + o)), st->err + o);
      pray_vstore_i(pray_vsel(cached, ione, pray_vload_i(st->has_last + o)), st->has_last + o);
      pray_vstore_i(pray_vsel(cached, cheap + 1, cheap), st->cheap + o);
    }
  }
}

/* Lane l takes the next ray of the source; returns 0 when none is left. */
PRAY_INLINE int pray_lane_fetch(PrayLanes* st, int l, const PrayLaneFrame* f, PrayLaneSource* src) {
  PRAY_GLOBAL const int* entries = 0;
  int count = 0;
  float px = 0, py = 0;
  const int id = pray_lane_next(src, &entries, &count, &px, &py);
  if (id < 0) return 0;
  pray_lane_start(st, l, f, id, entries, count, px, py);
  return 1;
}

/* Every ray of the source, PRAY_LANES at a time: the vector step for all
 * lanes, then the scalar step of the lanes it left something to, a finished
 * ray's lane refilled at once. */
PRAY_INLINE void pray_lanes_run(PrayLanes* st, const PrayLaneFrame* f, PrayLaneSource* src) {
  const int adaptive = f->optics.integrator == PRAY_INTEGRATOR_AUTO;
  int running = 0, l, u;
  for (l = 0; l < PRAY_LANES; ++l) {
    pray_lane_idle(st, l);
    running += pray_lane_fetch(st, l, f, src);
  }
  while (running > 0) {
    pray_lanes_step(st, f, adaptive);
    for (u = 0; u < PRAY_LANE_GROUPS; ++u) {
      const int o = u * PRAY_LANE_WIDTH;
      if (!pray_vany((pray_vload_i(st->redo + o) | pray_vload_i(st->outcome + o)) != 0)) continue;
      for (l = o; l < o + PRAY_LANE_WIDTH; ++l) {
        if (!(st->redo[l] | st->outcome[l])) continue;
        if (pray_lane_scalar(st, l, f)) {
          pray_lane_done(src, st, l);
          pray_lane_idle(st, l);
          if (!pray_lane_fetch(st, l, f, src)) --running;
        }
      }
    }
  }
}
