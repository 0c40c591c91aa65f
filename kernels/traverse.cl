/* kernels/traverse.cl — ray traversal of a batch of tiles: one work-item per
 * pixel sorts its entry list near to far (depth, then face code: the same
 * order as the host's projection), walks the mesh and integrates
 * (pray_trace_ray, kernels/shared/traverse.h) and writes premultiplied RGBA,
 * its cost (steps, path length), status and first entry face, and the
 * integrator's piece counts per work-group.  Entries come in
 * fixed slots (capacity > 0) or per-pixel lists (project.cl).  Every loop is bounded: the
 * entry list by its length, the walk by step_cap (a lost ray, never a hang).
 * pray_traverse_lanes (below) does the same for the pixels of a few
 * work-groups in one work-item's vector lanes (kernels/shared/lanes.h); the
 * host picks it on CPU devices for float, the watertight walk, the constant
 * or auto integrator and point data. */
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

/* The traversal kernels' arguments, one list for both kernels: the mesh, the
 * screen vertices (4 reals each, traverse.h), the transfer function and the
 * pre-integration table (integrate.h), the cell scalars (null for point
 * data), the batch's tiles (each tile's rectangle x0, y0, x1, y1 and first
 * batch pixel, and the tile of every work-group), the entry lists (fixed
 * slots or per-pixel lists, pray_pixel_entries), the outputs (types.h's
 * PRAY_OUT_* sections), the work-groups' piece counts (PRAY_GROUP_COUNTS
 * each) and the scalar arguments (types.h).  The host sets them once for
 * either kernel (host/render/opencl/opencl_backend.cpp). */
#define PRAY_TRAVERSE_ARGS                                                                        \
  __global const PrayTet *tets, __global const PRAY_REAL *sv, __global const float *tf,           \
      __global const float *table, __global const float *cell_s, __global const int4 *tile_rect,  \
      __global const int *tile_base, __global const int *group_tile, __global const int *offsets, \
      __global int *entry_face, __global PRAY_REAL *entry_depth, __global uint *out,              \
      __global uint *piece_counts, const PRAY_FN(PrayTraverseParams) params

/* The output sections of a batch of n pixels (types.h). */
typedef struct PrayOutputs {
  __global float* rgba;
  __global uint* steps;
  __global float* path;
  __global int* entry;
  __global int* last_entry;
  __global float* path_before_last;
  __global uchar* status;
} PrayOutputs;

inline PrayOutputs pray_outputs(__global uint* out, int n) {
  PrayOutputs o;
  o.rgba = (__global float*)(out + PRAY_OUT_RGBA * (long)n);
  o.steps = out + PRAY_OUT_STEPS * (long)n;
  o.path = (__global float*)(out + PRAY_OUT_PATH * (long)n);
  o.entry = (__global int*)(out + PRAY_OUT_ENTRY * (long)n);
  o.last_entry = (__global int*)(out + PRAY_OUT_LAST_ENTRY * (long)n);
  o.path_before_last = (__global float*)(out + PRAY_OUT_PATH_BEFORE_LAST * (long)n);
  o.status = (__global uchar*)(out + PRAY_OUT_STATUS * (long)n);
  return o;
}

/* Batch pixel p's outputs: premultiplied colour and opacity, its costs,
 * status and first and last entry faces. */
inline void pray_write_pixel(const PrayOutputs* o, int p, float r, float g, float b, float a,
                             int steps, float path, unsigned status, int entry, int last_entry,
                             float path_before_last) {
  o->rgba[4 * p + 0] = r;
  o->rgba[4 * p + 1] = g;
  o->rgba[4 * p + 2] = b;
  o->rgba[4 * p + 3] = a;
  o->steps[p] = (uint)steps;
  o->path[p] = path;
  o->status[p] = (uchar)status;
  o->entry[p] = entry;
  o->last_entry[p] = last_entry;
  o->path_before_last[p] = path_before_last;
}

__kernel __attribute__((reqd_work_group_size(PRAY_GROUP, 1, 1))) void pray_traverse(
    PRAY_TRAVERSE_ARGS) {
  int p = get_global_id(0);
  int t, local_index, w, col, row, begin, end, steps = 0, last_entry = 0;
  int4 r;
  unsigned status = 0;
  PRAY_REAL path = 0, path_before_last = 0;
  PRAY_FN(PrayAccum) acc = PRAY_FN(pray_accum_init)();
  const PRAY_FN(PrayOptics) optics = PRAY_FN(pray_params_optics)(&params, tf, table);
  const PRAY_FN(PrayLens) lens = PRAY_FN(pray_params_lens)(&params);
  const PrayOutputs o = pray_outputs(out, params.n_pixels);
  if (p >= params.n_pixels) return;
  /* the tile holding batch pixel p: every tile starts on a work-group and is
   * padded to whole work-groups (the host's group_tile) */
  t = group_tile[get_group_id(0)];
  r = tile_rect[t];
  local_index = p - tile_base[t];
  w = r.z - r.x;
  if (local_index >= w * (r.w - r.y)) return; /* padding */
  col = r.x + local_index % w;
  row = r.y + local_index / w;
  pray_pixel_entries(offsets, params.capacity, p, &begin, &end);
  pray_sort_entries(entry_face, entry_depth, begin, end);
  if (end > begin)
    status = PRAY_FN(pray_trace_ray)(
        tets, sv, cell_s, entry_face + begin, end - begin, (PRAY_REAL)col + (PRAY_REAL)0.5,
        (PRAY_REAL)(params.height - row) - (PRAY_REAL)0.5, &optics, &lens, params.traversal,
        params.cutoff, params.step_cap, &acc, &steps, &path, &last_entry, &path_before_last);
  /* One pair of counters per work-group: a work-group runs on one core, so
   * its atomics never bounce a cache line between cores (one pair for the
   * whole batch cost two contended atomics per pixel); the host sums them. */
  if (params.integrator == PRAY_INTEGRATOR_AUTO && end > begin) {
    __global uint* counts = piece_counts + PRAY_GROUP_COUNTS * get_group_id(0);
    atomic_add(&counts[0], acc.cheap_pieces);
    atomic_add(&counts[1], acc.exact_pieces);
  }
  if ((params.integrator == PRAY_INTEGRATOR_AUTO || params.integrator == PRAY_INTEGRATOR_EXACT) &&
      end > begin)
    pray_group_error_max(piece_counts, (float)acc.err);
  pray_write_pixel(&o, p, (float)acc.r, (float)acc.g, (float)acc.b, (float)((PRAY_REAL)1 - acc.t),
                   steps, (float)path, status, end > begin ? entry_face[begin] : -1,
                   end > begin ? entry_face[begin + last_entry] : -1, (float)path_before_last);
}

#ifndef PRAY_USE_DOUBLE
/* pray_traverse_lanes — the same walk with PRAY_LANES rays in the lanes of a
 * work-item's vectors (kernels/shared/lanes.h, the cpu backend's lanes too),
 * in OpenCL C's own vector types of the device's native width
 * (PRAY_LANE_WIDTH, set by the host), so that the common step is vector code
 * whatever the compiler's vectoriser thinks.  One work-item walks the pixels
 * of PRAY_LANE_ITEM_GROUPS consecutive entries of group_tile, its lanes
 * refilled from them as rays finish; a work-group is one work-item.  Float,
 * watertight traversal, the constant and auto integrators, point data; the
 * host runs pray_traverse otherwise.  Its arguments are pray_traverse's
 * (table, cell_s and the traversal unused). */
#if !defined(PRAY_LANE_WIDTH) || !defined(PRAY_LANE_GROUPS) || !defined(PRAY_LANE_ITEM_GROUPS)
#error "the host sets PRAY_LANE_WIDTH, PRAY_LANE_GROUPS and PRAY_LANE_ITEM_GROUPS"
#endif
/* clang-format off */
#include "shared/vector.h"
#include "shared/lanes.h"
/* clang-format on */

/* The lanes' ray source (lanes.h): the work-item's batch pixels in order. */
struct PrayLaneSource {
  __global const int4* tile_rect;
  __global const int* tile_base;
  __global const int* group_tile;
  __global const int* offsets;
  __global int* entry_face;
  __global float* entry_depth;
  PrayOutputs out;
  int height, capacity;
  int next, end;     /* batch pixels [next, end) are still to come */
  uint cheap, exact; /* the piece counts of the finished rays */
  float err;         /* their largest error bound */
};

inline int pray_lane_next(PrayLaneSource* s, __global const int** entries, int* count, float* px,
                          float* py) {
  while (s->next < s->end) {
    const int p = s->next++;
    const int t = s->group_tile[p / PRAY_GROUP];
    const int4 r = s->tile_rect[t];
    const int w = r.z - r.x, local_index = p - s->tile_base[t];
    int begin, end;
    if (local_index >= w * (r.w - r.y)) continue; /* padding */
    pray_pixel_entries(s->offsets, s->capacity, p, &begin, &end);
    if (end <= begin) { /* no entry: a missed ray's values */
      pray_write_pixel(&s->out, p, 0.0f, 0.0f, 0.0f, 0.0f, 0, 0.0f, 0u, -1, -1, 0.0f);
      continue;
    }
    pray_sort_entries(s->entry_face, s->entry_depth, begin, end);
    *entries = s->entry_face + begin;
    *count = end - begin;
    *px = (float)(r.x + local_index % w) + 0.5f;
    *py = (float)(s->height - (r.y + local_index / w)) - 0.5f;
    return p;
  }
  return -1;
}

inline void pray_lane_done(PrayLaneSource* s, const PrayLanes* st, int l) {
  pray_write_pixel(&s->out, st->ray[l], st->ar[l], st->ag[l], st->ab[l], 1.0f - st->at[l],
                   st->steps[l], st->path[l], (unsigned)st->status[l], st->entries[l][0],
                   st->entries[l][pray_lane_last_entry(st, l)], st->path_before[l]);
  s->cheap += st->cheap[l];
  s->exact += st->exact[l];
  s->err = fmax(s->err, st->err[l]);
}

__kernel __attribute__((reqd_work_group_size(1, 1, 1))) void pray_traverse_lanes(
    PRAY_TRAVERSE_ARGS) {
  const int first = get_global_id(0) * (PRAY_GROUP * PRAY_LANE_ITEM_GROUPS);
  const PrayLaneFrame f = pray_lane_frame(tets, sv, tf, &params);
  PrayLanes st;
  PrayLaneSource src;
  src.tile_rect = tile_rect;
  src.tile_base = tile_base;
  src.group_tile = group_tile;
  src.offsets = offsets;
  src.entry_face = entry_face;
  src.entry_depth = entry_depth;
  src.out = pray_outputs(out, params.n_pixels);
  src.height = params.height;
  src.capacity = params.capacity;
  src.next = first;
  src.end = min(first + PRAY_GROUP * PRAY_LANE_ITEM_GROUPS, params.n_pixels);
  src.cheap = src.exact = 0;
  src.err = 0.0f;
  pray_lanes_run(&st, &f, &src);
  /* the work-item's counts in its first work-group's (the host sums them) */
  if (params.integrator == PRAY_INTEGRATOR_AUTO) {
    __global uint* counts = piece_counts + PRAY_GROUP_COUNTS * (first / PRAY_GROUP);
    if (src.cheap | src.exact) {
      atomic_add(&counts[0], src.cheap);
      atomic_add(&counts[1], src.exact);
    }
    if (src.err > 0.0f) atomic_max(&counts[2], as_uint(src.err));
  }
}
#endif
