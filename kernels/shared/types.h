/* kernels/shared/types.h — the flat records that cross the host/kernel line.
 * Owns: the tetrahedron record, the face-numbering convention, status flags.
 * Plain C99 / OpenCL C: no precision-dependent types here (see math.h).
 */
#ifndef PRAY_SHARED_TYPES_H
#define PRAY_SHARED_TYPES_H

#include "compat.h"

/* One tetrahedron, 32 bytes.  v: vertex ids, positively oriented
 * (det(v1-v0, v2-v0, v3-v0) > 0).  n[f]: the neighbour across local face f
 * (the face opposite v[f]) encoded as (tet << 2) | local face index in that
 * tet, or -1 where face f lies on the boundary. */
typedef struct PrayTet {
  int v[4];
  int n[4];
} PrayTet;

/* Local face f is opposite v[f]; its vertices in outward (counter-clockwise
 * seen from outside) order are, for a positively oriented tet:
 *   f0 = (1,2,3)  f1 = (0,3,2)  f2 = (0,1,3)  f3 = (0,2,1).
 * Packed as 3 nibbles per face, 16 bits per face. */
#define PRAY_FACE_CODES 0x0120031002300321UL
PRAY_INLINE int pray_face_local_vertex(int f, int k) {
  return (int)((PRAY_FACE_CODES >> (16 * f + 4 * k)) & 0xFUL);
}

/* Boundary (external) faces are stored as (tet << 2) | local face. */
PRAY_INLINE int pray_face_tet(int face_code) {
  return face_code >> 2;
}
PRAY_INLINE int pray_face_local(int face_code) {
  return face_code & 3;
}

/* Transfer function piece records (tf.h): the offsets in floats. */
#define PRAY_TF_RECORD 16 /* floats per record */
#define PRAY_TF_LO 0      /* the piece covers lo <= s < hi */
#define PRAY_TF_HI 1
#define PRAY_TF_ORIGIN 2       /* s of the value below */
#define PRAY_TF_COLOUR_SLOPE 3 /* max(|dr|, |dg|, |db|) / ds */
#define PRAY_TF_VALUE 4        /* r, g, b, a at the origin */
#define PRAY_TF_SLOPE 8        /* d(r, g, b, a) / ds, rounded to float */
#define PRAY_TF_SLOPE_LO 12    /* the slope's rounding error */

/* Per-ray status bits written by the traversal. */
#define PRAY_RAY_ENTERED 1u    /* the ray entered the mesh at least once */
#define PRAY_RAY_LOST 2u       /* stopped without leaving the mesh for good */
#define PRAY_RAY_TERMINATED 4u /* early ray termination (opacity cut-off) */
#define PRAY_RAY_DEGENERATE 8u /* at least one step needed the fallback exit */

/* Integrator identifiers (kernels/shared/integrate.h). */
#define PRAY_INTEGRATOR_CONSTANT 0
#define PRAY_INTEGRATOR_LINEAR 1
#define PRAY_INTEGRATOR_PREINTEGRATED 2
#define PRAY_INTEGRATOR_EXACT 3
#define PRAY_INTEGRATOR_AUTO 4

/* Traversal exit tests (kernels/shared/traverse.h). */
#define PRAY_TRAVERSAL_WATERTIGHT 0
#define PRAY_TRAVERSAL_PLANE 1

/* The scalar arguments of a traversal, in the precision REAL: what the
 * integrators (PrayOptics, integrate.h: pray_params_optics), the lens
 * (PrayLens, lens.h: pray_params_lens) and the walk read besides the mesh,
 * the screen vertices and the tables, and the shape of an OpenCL batch.  One
 * record for the cpu backend and the kernels' argument (kernels/traverse.cl),
 * filled on the host by traverse_params (host/render/traverse_params.h).
 * Reals first, then ints, no padding: the same layout for the host's
 * compiler and OpenCL's (the host checks the size). */
#define PRAY_DECLARE_TRAVERSE_PARAMS(REAL, NAME)                                          \
  typedef struct NAME {                                                                   \
    REAL tolerance; /* auto: the integration's share of the pixel's error budget */       \
    REAL cutoff;    /* early ray termination at this transmittance */                     \
    REAL lens_origin_x, lens_origin_y, lens_inv_focal, lens_depth_scale; /* PrayLens */   \
    int tf_n;        /* transfer function control points */                               \
    int integrator;  /* PRAY_INTEGRATOR_* */                                              \
    int substeps;    /* linear:k */                                                       \
    int table_n;     /* preintegrated: the table's side */                                \
    int traversal;   /* PRAY_TRAVERSAL_* */                                               \
    int step_cap;    /* steps per ray before it counts as lost */                         \
    int perspective; /* PrayLens::perspective */                                          \
    int height;      /* image rows: pixel row r has its centre at y = height - r - 1/2 */ \
    int n_pixels;    /* OpenCL: the batch's pixels, padded to whole work-groups */        \
    int capacity;    /* OpenCL: entry slots per pixel, 0 for per-pixel lists */           \
  } NAME;
PRAY_DECLARE_TRAVERSE_PARAMS(float, PrayTraverseParams_f)
#if !defined(__OPENCL_VERSION__) || defined(PRAY_USE_DOUBLE)
PRAY_DECLARE_TRAVERSE_PARAMS(double, PrayTraverseParams_d)
#endif

/* The traversal kernels' per-pixel outputs, one buffer of a batch's n_pixels
 * pixels in sections, each starting at its offset in units of 4 n_pixels
 * bytes: premultiplied RGBA (4 floats a pixel), the steps (uint), the world
 * path length (float), the first and the last entry face taken (int), the
 * path walked before that last entry (float) and the status bits (uchar). */
#define PRAY_OUT_RGBA 0
#define PRAY_OUT_STEPS 4
#define PRAY_OUT_PATH 5
#define PRAY_OUT_ENTRY 6
#define PRAY_OUT_LAST_ENTRY 7
#define PRAY_OUT_PATH_BEFORE_LAST 8
#define PRAY_OUT_STATUS 9
#define PRAY_OUT_WORDS 10 /* 4 n_pixels bytes each, the status section rounded up */

#endif /* PRAY_SHARED_TYPES_H */
