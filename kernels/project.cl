/* kernels/project.cl — face projection of a batch of tiles (section 4.2):
 * every candidate (visible face, tile) pair rasterises the face's pixel box
 * clipped to its tile (only pixels inside the tile are written, 4.2.1), row
 * by row over the span where the face can hold a pixel centre
 * (pray_face_row_span), and tests each pixel centre there with
 * pray_ray_enter, the traversal's own test.
 * One pass fills fixed slots (at most `capacity` entries per pixel, the common
 * case: a ray enters a mesh a few times); when a pixel has more, the host
 * falls back to per-pixel entry lists (CSR) in three steps: count, scan,
 * fill.  Entry order inside a pixel is sorted later (traverse.cl), so the
 * atomics leave no trace in the result. */
/* The prelude first, then the types, then the maths. */
/* clang-format off */
#include "shared/cl_prelude.h"
#include "shared/types.h"
#include "shared/math.h"
/* clang-format on */

/* Every pixel of the tile of candidate c (a visible face, a tile) whose
 * centre enters the face: BODY with pix its batch pixel, code the face and
 * ray its entry. */
#define PRAY_CANDIDATE_HITS(c, BODY)                                    \
  {                                                                     \
    int f = cand_face[c], t = cand_tile[c];                             \
    int4 r = tile_rect[t], b = face_box[f];                             \
    int code = face_code[f];                                            \
    int x0 = max(b.x, r.x), x1 = min(b.z, r.z - 1);                     \
    int y0 = max(b.y, r.y), y1 = min(b.w, r.w - 1);                     \
    int w = r.z - r.x, row, col, c0, c1;                                \
    PRAY_REAL fx[3], fy[3];                                             \
    PRAY_FN(pray_face_screen)(tets, sv, code, fx, fy);                  \
    for (row = y0; row <= y1; ++row) {                                  \
      PRAY_REAL py = (PRAY_REAL)(height - row) - (PRAY_REAL)0.5;        \
      if (!PRAY_FN(pray_face_row_span)(fx, fy, py, &c0, &c1)) continue; \
      for (col = max(x0, c0); col <= min(x1, c1); ++col) {              \
        PRAY_REAL px = (PRAY_REAL)col + (PRAY_REAL)0.5;                 \
        PRAY_FN(PrayRay) ray;                                           \
        if (PRAY_FN(pray_ray_enter)(&ray, tets, sv, code, px, py)) {    \
          int pix = tile_base[t] + (row - r.y) * w + (col - r.x);       \
          BODY                                                          \
        }                                                               \
      }                                                                 \
    }                                                                   \
  }

/* One work-item a candidate. */
#define PRAY_FOR_EACH_HIT(BODY) \
  int c = get_global_id(0);     \
  if (c >= n_cand) return;      \
  PRAY_CANDIDATE_HITS(c, BODY)

__kernel void pray_count_entries(__global const PrayTet* tets, __global const PRAY_REAL* sv,
                                 __global const int* face_code, __global const int4* face_box,
                                 __global const int* cand_face, __global const int* cand_tile,
                                 int n_cand, __global const int4* tile_rect,
                                 __global const int* tile_base, int height, __global int* counts) {
  PRAY_FOR_EACH_HIT(atomic_inc(&counts[pix]);)
}

__kernel void pray_fill_entries(__global const PrayTet* tets, __global const PRAY_REAL* sv,
                                __global const int* face_code, __global const int4* face_box,
                                __global const int* cand_face, __global const int* cand_tile,
                                int n_cand, __global const int4* tile_rect,
                                __global const int* tile_base, int height, __global int* cursor,
                                __global int* entry_face, __global PRAY_REAL* entry_depth) {
  PRAY_FOR_EACH_HIT(int slot = atomic_inc(&cursor[pix]); entry_face[slot] = code;
                    entry_depth[slot] = ray.z_in;)
}

/* Slot k of pixel pix at pix * capacity + k; counts[pix] ends as the pixel's
 * number of entries, which may exceed capacity: then *overflow is set (the
 * host redoes the batch with the CSR passes). */
__kernel void pray_fill_slots(__global const PrayTet* tets, __global const PRAY_REAL* sv,
                              __global const int* face_code, __global const int4* face_box,
                              __global const int* cand_face, __global const int* cand_tile,
                              int n_cand, __global const int4* tile_rect,
                              __global const int* tile_base, int height, int capacity,
                              __global int* counts, __global int* entry_face,
                              __global PRAY_REAL* entry_depth, __global int* overflow) {
  PRAY_FOR_EACH_HIT(int slot = atomic_inc(&counts[pix]); if (slot < capacity) {
    entry_face[pix * capacity + slot] = code;
    entry_depth[pix * capacity + slot] = ray.z_in;
  } else overflow[0] = 1;)
}

/* The same for a CPU device, one work-item a tile of the batch, through its
 * candidates (cand_tile ascends: tile k's are [cand_first[k],
 * cand_first[k + 1])): no two work-items write one pixel, so its count needs
 * no atomic (each one a locked instruction, which drains the core's store
 * buffer: most of pray_fill_slots' time on a CPU). */
__kernel void pray_fill_slots_tiles(__global const PrayTet* tets, __global const PRAY_REAL* sv,
                                    __global const int* face_code, __global const int4* face_box,
                                    __global const int* cand_face, __global const int* cand_tile,
                                    int n_cand, __global const int4* tile_rect,
                                    __global const int* tile_base, int height, int capacity,
                                    __global int* counts, __global int* entry_face,
                                    __global PRAY_REAL* entry_depth, __global int* overflow,
                                    __global const int* cand_first, int n_tiles) {
  const int k = get_global_id(0);
  int c;
  if (k >= n_tiles) return;
  for (c = cand_first[k]; c < cand_first[k + 1] && c < n_cand; ++c)
    PRAY_CANDIDATE_HITS(
        c, int slot = counts[pix]++; if (slot < capacity) {
          entry_face[pix * capacity + slot] = code;
          entry_depth[pix * capacity + slot] = ray.z_in;
        } else overflow[0] = 1;)
}

/* Exclusive scan of counts[0..n) into offsets[0..n] in chunks of `chunk`:
 * pass 1 sums each chunk, pass 2 scans the chunk sums (one work-item), pass 3
 * writes the offsets of each chunk and a copy into cursor (the fill pass's
 * per-pixel write positions). */
__kernel void pray_scan_chunks(__global const int* counts, int n, int chunk,
                               __global int* chunk_sum) {
  int g = get_global_id(0), i, end, sum = 0;
  if (g * chunk >= n) return;
  end = min(n, (g + 1) * chunk);
  for (i = g * chunk; i < end; ++i) sum += counts[i];
  chunk_sum[g] = sum;
}

__kernel void pray_scan_sums(__global int* chunk_sum, int n_chunks, __global int* total) {
  int i, run = 0;
  if (get_global_id(0) != 0) return;
  for (i = 0; i < n_chunks; ++i) {
    int s = chunk_sum[i];
    chunk_sum[i] = run;
    run += s;
  }
  total[0] = run;
}

__kernel void pray_scan_write(__global const int* counts, int n, int chunk,
                              __global const int* chunk_sum, __global int* offsets,
                              __global int* cursor, __global const int* total) {
  int g = get_global_id(0), i, end, run;
  if (g * chunk >= n) return;
  end = min(n, (g + 1) * chunk);
  run = chunk_sum[g];
  for (i = g * chunk; i < end; ++i) {
    offsets[i] = run;
    cursor[i] = run;
    run += counts[i];
  }
  if (end == n) offsets[n] = total[0];
}
