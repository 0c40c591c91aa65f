/* kernels/selftest.cl — thin wrappers that run the shared functions of
 * kernels/shared on arrays, so the kernel tests can compare them with the
 * same functions compiled as C++ (tests/kernel).  Not used for rendering. */
/* The prelude first, then the types, then the maths. */
/* clang-format off */
#include "shared/cl_prelude.h"
#include "shared/types.h"
#include "shared/math.h"
/* clang-format on */

__kernel void selftest_edge_value(__global const int* ids, __global const PRAY_REAL* xy,
                                  __global PRAY_REAL* out, int n) {
  int i = get_global_id(0);
  if (i >= n) return;
  out[i] = PRAY_FN(pray_edge_value)(ids[2 * i], xy[6 * i], xy[6 * i + 1], xy[6 * i + 2],
                                    ids[2 * i + 1], xy[6 * i + 3], xy[6 * i + 4], xy[6 * i + 5]);
}

__kernel void selftest_tf_eval(__global const float* tf, int tf_n, __global const PRAY_REAL* s,
                               __global PRAY_REAL* out, int n) {
  int i = get_global_id(0);
  PRAY_FN(PrayRgba) c;
  if (i >= n) return;
  c = PRAY_FN(pray_tf_eval)(tf, tf_n, s[i]);
  out[4 * i] = c.r;
  out[4 * i + 1] = c.g;
  out[4 * i + 2] = c.b;
  out[4 * i + 3] = c.a;
}

/* in: 3 per case (len, s0, s1); out: (r, g, b, t) after one segment */
__kernel void selftest_integrate(__global const float* tf, int tf_n, int integrator, int substeps,
                                 __global const PRAY_REAL* in, __global PRAY_REAL* out, int n,
                                 __global const float* table, int table_n) {
  int i = get_global_id(0);
  PRAY_FN(PrayAccum) acc = PRAY_FN(pray_accum_init)();
  PRAY_FN(PrayOptics) optics;
  if (i >= n) return;
  optics.tf = tf;
  optics.tf_n = tf_n;
  optics.integrator = integrator;
  optics.substeps = substeps;
  optics.tolerance = (PRAY_REAL)1e-3;
  optics.table = table;
  optics.table_n = table_n;
  PRAY_FN(pray_integrate_segment)(&acc, &optics, in[3 * i], in[3 * i + 1], in[3 * i + 2]);
  out[4 * i] = acc.r;
  out[4 * i + 1] = acc.g;
  out[4 * i + 2] = acc.b;
  out[4 * i + 3] = acc.t;
}

/* One ray per case: enter through face_code[i] at (px, py), take one step.
 * out_i: 4 per case (entered, step result, degenerate, next tet code);
 * out_r: 4 per case (len, s_from, s_to, z after the step). */
__kernel void selftest_ray_step(__global const PrayTet* tets, __global const PRAY_REAL* sv,
                                __global const int* face_code, __global const PRAY_REAL* pxy,
                                __global int* out_i, __global PRAY_REAL* out_r, int n) {
  int i = get_global_id(0), degenerate = 0, where, entered;
  PRAY_FN(PrayRay) ray;
  PRAY_REAL len, s0, s1;
  if (i >= n) return;
  entered = PRAY_FN(pray_ray_enter)(&ray, tets, sv, face_code[i], pxy[2 * i], pxy[2 * i + 1]);
  where = PRAY_FN(pray_ray_step)(&ray, tets, sv, pxy[2 * i], pxy[2 * i + 1], &len, &s0, &s1,
                                 &degenerate);
  out_i[4 * i] = entered;
  out_i[4 * i + 1] = where;
  out_i[4 * i + 2] = degenerate;
  out_i[4 * i + 3] = where == PRAY_STEP_INSIDE ? (ray.tet << 2) | ray.face : -1;
  out_r[4 * i] = len;
  out_r[4 * i + 1] = s0;
  out_r[4 * i + 2] = s1;
  out_r[4 * i + 3] = ray.z_in;
}
