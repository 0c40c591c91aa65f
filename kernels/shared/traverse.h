/* kernels/shared/traverse.h — walking one ray from tetrahedron to tetrahedron.
 * Instantiated per precision (PRAY_REAL, PRAY_FN); needs predicates.h, tf.h,
 * integrate.h.  Owns: ray state, entry, one traversal step, the per-ray loop
 * used by the cpu backend and the OpenCL kernel alike.
 *
 * Screen vertices `sv` hold 4 reals per vertex: (x, y) in pixels, z depth in
 * world units (larger = nearer the viewer; rays travel towards -z) and the
 * normalised scalar.  The ray of a pixel is the vertical line through its
 * centre (px, py).
 *
 * Step (cf. section 3.4, "find next face"): the ray is inside tet t, having
 * entered through face (a,b,c), counter-clockwise around p, with edge values
 * lam = (orient(b,c,p), orient(c,a,p), orient(a,b,p)) all on the left.  With
 * d the fourth vertex and sigma_x = orient(d, x, p), the exit face replaces
 *   a  if  sigma_b left and sigma_c right   -> face (d,b,c)
 *   b  if  sigma_c left and sigma_a right   -> face (a,d,c)
 *   c  if  sigma_a left and sigma_b right   -> face (a,b,d)
 * For any sign triple that is not constant exactly one rule fires (a cyclic
 * sequence of three signs has one left->right change); a constant triple is
 * impossible for consistent signs (predicates.h) and is handled by a counted
 * fallback.  The exit point's barycentric weights are edge values already at
 * hand, so the exit depth and scalar cost 2 dot products, and the next tet
 * starts from bitwise the same point.
 */

typedef struct PRAY_FN(PrayRay) {
  int tet;                /* current tetrahedron */
  int face;               /* local index of its entry face (= of the opposite vertex) */
  int id[3];              /* entry face vertex ids, counter-clockwise around p */
  PRAY_REAL ux[3], uy[3]; /* their positions relative to the pixel centre */
  PRAY_REAL z[3], s[3];   /* their depth and scalar */
  PRAY_REAL lam[3];       /* edge value opposite each: entry point barycentrics */
  PRAY_REAL z_in, s_in;   /* the entry point */
} PRAY_FN(PrayRay);

#define PRAY_STEP_INSIDE 0
#define PRAY_STEP_EXITED 1
#define PRAY_STEP_LOST 2 /* the plane test found no exit face */

/* lam_i = edge value of the edge opposite slot i. */
PRAY_HOT void PRAY_FN(pray_face_lambdas)(const int* id, const PRAY_REAL* ux, const PRAY_REAL* uy,
                                         const PRAY_REAL* z, PRAY_REAL* lam) {
  lam[0] = PRAY_FN(pray_edge_value)(id[1], ux[1], uy[1], z[1], id[2], ux[2], uy[2], z[2]);
  lam[1] = PRAY_FN(pray_edge_value)(id[2], ux[2], uy[2], z[2], id[0], ux[0], uy[0], z[0]);
  lam[2] = PRAY_FN(pray_edge_value)(id[0], ux[0], uy[0], z[0], id[1], ux[1], uy[1], z[1]);
}

/* Barycentric interpolation of (z, s) with unnormalised weights w. */
PRAY_HOT void PRAY_FN(pray_interpolate)(const PRAY_REAL* w, const PRAY_REAL* z, const PRAY_REAL* s,
                                        PRAY_REAL* z_out, PRAY_REAL* s_out, PRAY_REAL z_keep,
                                        PRAY_REAL s_keep) {
  PRAY_REAL sum = w[0] + w[1] + w[2];
  if (sum > (PRAY_REAL)0) {
    const PRAY_REAL inv = (PRAY_REAL)1 / sum; /* one division, not two */
    *z_out = (w[0] * z[0] + w[1] * z[1] + w[2] * z[2]) * inv;
    *s_out = (w[0] * s[0] + w[1] * s[1] + w[2] * s[2]) * inv;
  } else { /* zero-area face: the point cannot move */
    *z_out = z_keep;
    *s_out = s_keep;
  }
}

/* Load boundary face `face_code` (outward order = counter-clockwise for a
 * front face) as the entry face of ray r at pixel centre (px, py).  Returns
 * non-zero when p is inside the face (it is, for faces from the projection). */
PRAY_HOT int PRAY_FN(pray_ray_enter)(PRAY_FN(PrayRay) * r, PRAY_GLOBAL const PrayTet* tets,
                                     PRAY_GLOBAL const PRAY_REAL* sv, int face_code, PRAY_REAL px,
                                     PRAY_REAL py) {
  int k;
  PRAY_GLOBAL const PrayTet* t;
  r->tet = pray_face_tet(face_code);
  r->face = pray_face_local(face_code);
  t = tets + r->tet;
  for (k = 0; k < 3; ++k) {
    int v = t->v[pray_face_local_vertex(r->face, k)];
    PRAY_GLOBAL const PRAY_REAL* q = sv + 4 * (long)v;
    r->id[k] = v;
    r->ux[k] = q[0] - px;
    r->uy[k] = q[1] - py;
    r->z[k] = q[2];
    r->s[k] = q[3];
  }
  PRAY_FN(pray_face_lambdas)(r->id, r->ux, r->uy, r->z, r->lam);
  PRAY_FN(pray_interpolate)(r->lam, r->z, r->s, &r->z_in, &r->s_in, r->z[0], r->s[0]);
  return PRAY_FN(pray_is_left)(r->lam[0]) && PRAY_FN(pray_is_left)(r->lam[1]) &&
         PRAY_FN(pray_is_left)(r->lam[2]);
}

/* The screen positions (x, y) of boundary face face_code's vertices, in the
 * order pray_ray_enter uses. */
PRAY_INLINE void PRAY_FN(pray_face_screen)(PRAY_GLOBAL const PrayTet* tets,
                                           PRAY_GLOBAL const PRAY_REAL* sv, int face_code,
                                           PRAY_REAL* x, PRAY_REAL* y) {
  PRAY_GLOBAL const PrayTet* t = tets + pray_face_tet(face_code);
  int k;
  for (k = 0; k < 3; ++k) {
    PRAY_GLOBAL const PRAY_REAL* q =
        sv + 4 * (long)t->v[pray_face_local_vertex(pray_face_local(face_code), k)];
    x[k] = q[0];
    y[k] = q[1];
  }
}

/* The pixel columns [*c0, *c1] of the row of centres py where a centre
 * (c + 0.5, py) can pass pray_ray_enter for the face (x, y): the row cut by
 * the three half-planes left of the edges (the test's inside), each widened
 * by a margin.  Returns 0 when no centre of the row can pass.  A filter
 * only: the entry test still decides every pixel of the span, so the margin
 * need only cover the rounding here and in the test's relative coordinates
 * (a few units of the last place of the coordinates; 64 of them taken) and
 * centres exactly on an edge (ties, and faces seen edge-on, whose pixels on
 * the line can enter by the tie rule, predicates.h).  Edge a -> b leaves p on
 * its left when (by - ay)(px - ax) < (bx - ax)(py - ay): for by > ay that is
 * px < x_c, the edge's crossing of the row, for by < ay px > x_c; a
 * horizontal edge keeps or rejects the whole row. */
PRAY_INLINE int PRAY_FN(pray_face_row_span)(const PRAY_REAL* x, const PRAY_REAL* y, PRAY_REAL py,
                                            int* c0, int* c1) {
  const PRAY_REAL eps =
      (PRAY_REAL)(sizeof(PRAY_REAL) == 4 ? 5.9604644775390625e-8 : 1.1102230246251565e-16);
  PRAY_REAL lo = (PRAY_REAL)-1, hi = (PRAY_REAL)1073741824; /* columns -1 .. 2^30 - 1 */
  int k;
  for (k = 0; k < 3; ++k) {
    const int k1 = k == 2 ? 0 : k + 1;
    const PRAY_REAL ax = x[k], ay = y[k], bx = x[k1], by = y[k1];
    const PRAY_REAL dy = by - ay, dx = bx - ax, u = py - ay;
    const PRAY_REAL scale = PRAY_FABS(ax) + PRAY_FABS(bx) + PRAY_FABS(ay) + PRAY_FABS(by) +
                            PRAY_FABS(py) + (PRAY_REAL)1;
    if (dy == (PRAY_REAL)0) { /* horizontal: (bx - ax)(py - ay) >= 0, up to rounding */
      if (dx * u < -(PRAY_REAL)64 * eps * scale * (PRAY_FABS(dx) + (PRAY_REAL)1)) return 0;
    } else {
      const PRAY_REAL xc = ax + dx * (u / dy);
      const PRAY_REAL margin = (PRAY_REAL)64 * eps * (scale + PRAY_FABS(xc));
      if (!PRAY_ISFINITE(xc)) continue; /* a near-horizontal edge far away: no bound */
      if (dy > (PRAY_REAL)0)
        hi = PRAY_FMIN(hi, xc + margin);
      else
        lo = PRAY_FMAX(lo, xc - margin);
    }
  }
  if (!(lo <= hi)) return 0;
  /* centres c + 0.5 in [lo, hi] */
  *c0 = (int)-PRAY_FLOOR(-(lo - (PRAY_REAL)0.5));
  *c1 = (int)PRAY_FLOOR(hi - (PRAY_REAL)0.5);
  return *c0 <= *c1;
}

/* One step through the current tet: finds the exit face, returns the segment
 * (length along the ray and scalar at both ends) and moves r to the
 * neighbour.  Returns PRAY_STEP_EXITED when the exit face is on the boundary.
 * *degenerate is set when the exit needed the fallback. */
PRAY_HOT int PRAY_FN(pray_ray_step)(PRAY_FN(PrayRay) * r, PRAY_GLOBAL const PrayTet* tets,
                                    PRAY_GLOBAL const PRAY_REAL* sv, PRAY_REAL px, PRAY_REAL py,
                                    PRAY_REAL* len, PRAY_REAL* s_from, PRAY_REAL* s_to,
                                    int* degenerate) {
  PRAY_GLOBAL const PrayTet* t = tets + r->tet;
  int d = t->v[r->face];
  PRAY_GLOBAL const PRAY_REAL* q = sv + 4 * (long)d;
  PRAY_REAL dx = q[0] - px, dy = q[1] - py, dz = q[2];
  /* sigma_x = orient(d, x, p) */
  PRAY_REAL sa = PRAY_FN(pray_edge_value)(d, dx, dy, dz, r->id[0], r->ux[0], r->uy[0], r->z[0]);
  PRAY_REAL sb = PRAY_FN(pray_edge_value)(d, dx, dy, dz, r->id[1], r->ux[1], r->uy[1], r->z[1]);
  PRAY_REAL sc = PRAY_FN(pray_edge_value)(d, dx, dy, dz, r->id[2], r->ux[2], r->uy[2], r->z[2]);
  int la = PRAY_FN(pray_is_left)(sa), lb = PRAY_FN(pray_is_left)(sb),
      lc = PRAY_FN(pray_is_left)(sc);
  int k, gone, nb;
  PRAY_REAL w[3], z_out, s_out;
/* The exit face replaces slot SLOT by d.  Spelt out per slot so that every
 * index into the ray is a constant: the ray stays in registers (an index
 * chosen at run time forces it into memory). */
#define PRAY_EXIT_THROUGH(SLOT, W0, W1, W2) \
  do {                                      \
    w[0] = (W0);                            \
    w[1] = (W1);                            \
    w[2] = (W2);                            \
    gone = r->id[SLOT];                     \
    r->id[SLOT] = d;                        \
    r->ux[SLOT] = dx;                       \
    r->uy[SLOT] = dy;                       \
    r->z[SLOT] = dz;                        \
    r->s[SLOT] = q[3];                      \
  } while (0)
  if (lb && !lc) /* (d,b,c) */
    PRAY_EXIT_THROUGH(0, r->lam[0], -sc, sb);
  else if (lc && !la) /* (a,d,c) */
    PRAY_EXIT_THROUGH(1, sc, r->lam[1], -sa);
  else if (la && !lb) /* (a,b,d) */
    PRAY_EXIT_THROUGH(2, -sb, sa, r->lam[2]);
  else {
    /* Inconsistent signs (degenerate or inverted tet): take the candidate
     * whose smallest weight is largest, clamp negative weights. */
    PRAY_REAL m0 = PRAY_FMIN(r->lam[0], PRAY_FMIN(-sc, sb));
    PRAY_REAL m1 = PRAY_FMIN(sc, PRAY_FMIN(r->lam[1], -sa));
    PRAY_REAL m2 = PRAY_FMIN(-sb, PRAY_FMIN(sa, r->lam[2]));
    if (m0 >= m1 && m0 >= m2)
      PRAY_EXIT_THROUGH(0, r->lam[0], -sc, sb);
    else if (m1 >= m2)
      PRAY_EXIT_THROUGH(1, sc, r->lam[1], -sa);
    else
      PRAY_EXIT_THROUGH(2, -sb, sa, r->lam[2]);
    for (k = 0; k < 3; ++k) w[k] = PRAY_FMAX(w[k], (PRAY_REAL)0);
    *degenerate = 1;
  }
#undef PRAY_EXIT_THROUGH
  PRAY_FN(pray_interpolate)(w, r->z, r->s, &z_out, &s_out, r->z_in, r->s_in);
  *len = PRAY_FMAX(r->z_in - z_out, (PRAY_REAL)0);
  *s_from = r->s_in;
  *s_to = s_out;
  r->lam[0] = w[0];
  r->lam[1] = w[1];
  r->lam[2] = w[2];
  r->z_in = z_out;
  r->s_in = s_out;
  /* the exit face is opposite the replaced vertex */
  k = t->v[0] == gone ? 0 : (t->v[1] == gone ? 1 : (t->v[2] == gone ? 2 : 3));
  nb = t->n[k];
  if (nb < 0) return PRAY_STEP_EXITED;
  r->tet = nb >> 2;
  r->face = nb & 3;
  return PRAY_STEP_INSIDE;
}

/* ME-Ray's exit test (section 3.4), for comparison (--traversal plane): the
 * ray meets the plane of each other face of the tet at the depth its
 * barycentric coordinates give (plain float products, no tie rule); the exit
 * is the nearest face ahead of the entry point.  Rays through edges and
 * vertices see ties that two tets may break differently: a ray can leave
 * through a face it does not cross, find no face ahead in the next tet
 * (PRAY_STEP_LOST) or walk in circles until the step cap. */
PRAY_INLINE int PRAY_FN(pray_ray_step_plane)(PRAY_FN(PrayRay) * r, PRAY_GLOBAL const PrayTet* tets,
                                             PRAY_GLOBAL const PRAY_REAL* sv, PRAY_REAL px,
                                             PRAY_REAL py, PRAY_REAL* len, PRAY_REAL* s_from,
                                             PRAY_REAL* s_to) {
  PRAY_GLOBAL const PrayTet* t = tets + r->tet;
  int best = -1, f, k, nb;
  PRAY_REAL z_best = 0, s_best = 0;
  for (f = 0; f < 4; ++f) {
    PRAY_REAL ux[3], uy[3], z[3], s[3], l0, l1, l2, sum, zf;
    if (f == r->face) continue;
    for (k = 0; k < 3; ++k) {
      PRAY_GLOBAL const PRAY_REAL* q = sv + 4 * (long)t->v[pray_face_local_vertex(f, k)];
      ux[k] = q[0] - px;
      uy[k] = q[1] - py;
      z[k] = q[2];
      s[k] = q[3];
    }
    l0 = ux[1] * uy[2] - uy[1] * ux[2];
    l1 = ux[2] * uy[0] - uy[2] * ux[0];
    l2 = ux[0] * uy[1] - uy[0] * ux[1];
    sum = l0 + l1 + l2;
    if (sum == (PRAY_REAL)0) continue; /* seen edge-on */
    zf = (l0 * z[0] + l1 * z[1] + l2 * z[2]) / sum;
    if (zf <= r->z_in && (best < 0 || zf > z_best)) {
      best = f;
      z_best = zf;
      s_best = (l0 * s[0] + l1 * s[1] + l2 * s[2]) / sum;
    }
  }
  if (best < 0) return PRAY_STEP_LOST;
  *len = r->z_in - z_best;
  *s_from = r->s_in;
  *s_to = s_best;
  r->z_in = z_best;
  r->s_in = s_best;
  nb = t->n[best];
  if (nb < 0) return PRAY_STEP_EXITED;
  r->tet = nb >> 2;
  r->face = nb & 3;
  return PRAY_STEP_INSIDE;
}

/* The whole ray: enters at each of the pixel's front boundary faces in turn
 * (sorted near to far; along a ray, boundary crossings alternate entry/exit,
 * so the k-th re-entry is the k-th face of the list), walks and integrates
 * until it leaves for the last time, reaches the opacity cut-off
 * (transmittance <= cutoff) or the step cap.  Returns PRAY_RAY_* bits;
 * *steps_out counts tetrahedra traversed, *path_out the world length inside
 * the mesh (the two per-pixel cost measures of the load balancer);
 * *last_entry_out is the index in `entries` of the last entry the ray took
 * and *path_before_out the length it walked before that entry (0 for a ray
 * of one span: the warped cost estimate places a ray's cost on its first
 * and last spans, host/plan/estimate_warp.h).  A
 * perspective lens turns each screen-space segment into its eye-space
 * length and scalars before it is integrated (lens.h).
 * cell_s, when not null, holds a normalised scalar per tet (cell data): the
 * segment through a tet is then constant at its value instead of the
 * vertices' interpolation (the walk itself is the same). */
PRAY_INLINE unsigned PRAY_FN(pray_trace_ray)(
    PRAY_GLOBAL const PrayTet* tets, PRAY_GLOBAL const PRAY_REAL* sv,
    PRAY_GLOBAL const float* cell_s, PRAY_GLOBAL const int* entries, int n_entries, PRAY_REAL px,
    PRAY_REAL py, const PRAY_FN(PrayOptics) * optics, const PRAY_FN(PrayLens) * lens, int traversal,
    PRAY_REAL cutoff, int step_cap, PRAY_FN(PrayAccum) * acc, int* steps_out, PRAY_REAL* path_out,
    int* last_entry_out, PRAY_REAL* path_before_out) {
  unsigned status = 0;
  int steps = 0, e;
  PRAY_REAL path = 0, path_before = 0;
  const PRAY_REAL ray_scale =
      lens->perspective ? PRAY_FN(pray_lens_ray_scale)(lens, px, py) : (PRAY_REAL)1;
  for (e = 0; e < n_entries; ++e) {
    PRAY_FN(PrayRay) ray;
    int where = PRAY_STEP_INSIDE;
    /* The plane test's walks in circles: while the entry depth stays put a
     * plane step is a function of (tet, face) alone, so a state seen again is
     * a loop for ever.  Brent's cycle detection over those steps (the state
     * saved at powers of two, forgotten at any progress) finds it within
     * twice the loop's length: the ray is lost there, not at the step cap
     * (the same image: a step without progress adds nothing). */
    int saved_tet = -1, saved_face = 0, saved_power = 1, saved_age = 0;
    path_before = path;
    PRAY_FN(pray_ray_enter)(&ray, tets, sv, entries[e], px, py);
    status |= PRAY_RAY_ENTERED;
    while (where == PRAY_STEP_INSIDE) {
      PRAY_REAL len, s0, s1;
      int degenerate = 0;
      const int tet = ray.tet;       /* the step's tet (the step moves the ray on) */
      const PRAY_REAL w0 = ray.z_in; /* and its entry depth */
      if (steps >= step_cap) {
        status |= PRAY_RAY_LOST;
        goto done;
      }
      if (traversal == PRAY_TRAVERSAL_PLANE)
        where = PRAY_FN(pray_ray_step_plane)(&ray, tets, sv, px, py, &len, &s0, &s1);
      else
        where = PRAY_FN(pray_ray_step)(&ray, tets, sv, px, py, &len, &s0, &s1, &degenerate);
      ++steps;
      if (where == PRAY_STEP_LOST) {
        status |= PRAY_RAY_LOST;
        goto done;
      }
      if (degenerate) status |= PRAY_RAY_DEGENERATE;
      if (lens->perspective) PRAY_FN(pray_lens_segment)(ray_scale, w0, ray.z_in, &len, &s0, &s1);
      if (!PRAY_ISFINITE(len) || !PRAY_ISFINITE(s1)) {
        status |= PRAY_RAY_LOST;
        goto done;
      }
      /* The plane test may take an exit behind the entry: a step back is no
       * step (a negative length would add negative optical depth, and in
       * perspective, divided by two depths near the vanishing point, grow
       * without bound: colour inf and NaN). */
      if (traversal == PRAY_TRAVERSAL_PLANE && len < (PRAY_REAL)0) len = (PRAY_REAL)0;
      if (traversal == PRAY_TRAVERSAL_PLANE && where == PRAY_STEP_INSIDE) {
        if (len > (PRAY_REAL)0) {
          saved_tet = -1, saved_power = 1, saved_age = 0;
        } else if (ray.tet == saved_tet && ray.face == saved_face) {
          status |= PRAY_RAY_LOST;
          goto done;
        } else if (++saved_age == saved_power) {
          saved_tet = ray.tet, saved_face = ray.face, saved_power *= 2, saved_age = 0;
        }
      }
      path += len;
      if (cell_s) s0 = s1 = (PRAY_REAL)cell_s[tet];
      PRAY_FN(pray_integrate_segment)(acc, optics, len, s0, s1);
      if (acc->t <= cutoff) {
        acc->err += acc->t; /* the light left behind: at most t in each channel */
        status |= PRAY_RAY_TERMINATED;
        goto done;
      }
    }
  }
done:
  *steps_out = steps;
  *path_out = path;
  *last_entry_out = e < n_entries ? e : n_entries - 1;
  *path_before_out = path_before;
  return status;
}
