/* kernels/traverse.cl — ray traversal of a batch of tiles: one work-item per
 * pixel sorts its entry list near to far (depth, then face code: the same
 * order as the host's projection), walks the mesh and integrates
 * (pray_trace_ray, kernels/shared/traverse.h) and writes premultiplied RGBA,
 * its cost (steps, path length), status and first entry face, and the
 * integrator's piece counts per work-group.  Entries come in
 * fixed slots (capacity > 0) or per-pixel lists (project.cl).  Every loop is bounded: the
 * entry list by its length, the walk by step_cap (a lost ray, never a hang). */
#include "shared/cl_prelude.h"
#include "shared/types.h"
#include "shared/math.h"

__kernel __attribute__((reqd_work_group_size(64, 1, 1))) void pray_traverse(__global const PrayTet* tets, __global const PRAY_REAL* sv,
                            __global const float* tf, int tf_n, int integrator, int substeps,
                            PRAY_REAL tolerance, __global const float* table, int table_n,
                            int traversal, PRAY_REAL cutoff, int step_cap,
                            __global const int4* tile_rect,
                            __global const int* tile_base, __global const int* group_tile,
                            int n_pixels,
                            int height, __global const int* offsets, __global int* entry_face,
                            __global PRAY_REAL* entry_depth, __global float* out_rgba,
                            __global uint* out_steps, __global float* out_path,
                            __global uchar* out_status, __global int* out_entry,
                            __global uint* piece_counts, int capacity) {
  int p = get_global_id(0);
  int t, local_index, w, col, row, begin, end, a, steps = 0;
  int4 r;
  unsigned status = 0;
  PRAY_REAL path = 0;
  PRAY_FN(PrayAccum) acc = PRAY_FN(pray_accum_init)();
  PRAY_FN(PrayOptics) optics;
  if (p >= n_pixels) return;
  optics.tf = tf;
  optics.tf_n = tf_n;
  optics.integrator = integrator;
  optics.substeps = substeps;
  optics.tolerance = tolerance;
  optics.table = table;
  optics.table_n = table_n;
  /* the tile holding batch pixel p: every tile starts on a work-group and is
   * padded to whole work-groups (the host's group_tile) */
  t = group_tile[get_group_id(0)];
  r = tile_rect[t];
  local_index = p - tile_base[t];
  w = r.z - r.x;
  if (local_index >= w * (r.w - r.y)) return; /* padding */
  col = r.x + local_index % w;
  row = r.y + local_index / w;
  if (capacity > 0) { /* fixed slots (pray_fill_slots): offsets holds the counts */
    begin = p * capacity;
    end = begin + min(offsets[p], capacity);
  } else { /* per-pixel lists (CSR) */
    begin = offsets[p];
    end = offsets[p + 1];
  }
  /* insertion sort: depth descending (near first), then face code */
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
  if (end > begin)
    status = PRAY_FN(pray_trace_ray)(tets, sv, entry_face + begin, end - begin,
                                     (PRAY_REAL)col + (PRAY_REAL)0.5,
                                     (PRAY_REAL)(height - row) - (PRAY_REAL)0.5, &optics,
                                     traversal, cutoff, step_cap, &acc, &steps, &path);
  /* One pair of counters per work-group: a work-group runs on one core, so
   * its atomics never bounce a cache line between cores (one pair for the
   * whole batch cost two contended atomics per pixel); the host sums them. */
  if (integrator == PRAY_INTEGRATOR_AUTO && end > begin) {
    __global uint* counts = piece_counts + 2 * get_group_id(0);
    atomic_add(&counts[0], acc.cheap_pieces);
    atomic_add(&counts[1], acc.exact_pieces);
  }
  out_rgba[4 * p + 0] = (float)acc.r;
  out_rgba[4 * p + 1] = (float)acc.g;
  out_rgba[4 * p + 2] = (float)acc.b;
  out_rgba[4 * p + 3] = (float)((PRAY_REAL)1 - acc.t);
  out_steps[p] = (uint)steps;
  out_path[p] = (float)path;
  out_status[p] = (uchar)status;
  out_entry[p] = end > begin ? entry_face[begin] : -1;
}
