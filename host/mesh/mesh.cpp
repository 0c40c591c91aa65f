// host/mesh/mesh.cpp — validation, orientation, adjacency, boundary faces.
#include "mesh/mesh.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <numeric>
#include <sstream>

#include "util/log.h"
#include "util/memory.h"
#include "util/text_reader.h"

namespace pray {

double tet_volume6(const float* a, const float* b, const float* c, const float* d) {
  const double ux = double(b[0]) - a[0], uy = double(b[1]) - a[1], uz = double(b[2]) - a[2];
  const double vx = double(c[0]) - a[0], vy = double(c[1]) - a[1], vz = double(c[2]) - a[2];
  const double wx = double(d[0]) - a[0], wy = double(d[1]) - a[1], wz = double(d[2]) - a[2];
  return ux * (vy * wz - vz * wy) - uy * (vx * wz - vz * wx) + uz * (vx * wy - vy * wx);
}

void RawMesh::add_hexahedron(const std::array<int32_t, 8>& v, int64_t record) {
  // VTK_HEXAHEDRON faces as cycles of local indices: the first (the bottom)
  // turns the other way round the cell from the other five.
  static constexpr int kFaces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                       {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  int apex = 0;
  for (int i = 1; i < 8; ++i)
    if (v[i] < v[apex]) apex = i;
  const size_t first_tet = tet_count();
  int positive = 0, negative = 0;  // the split's orientations, seen from the faces' turning
  for (const auto& f : kFaces) {
    if (std::find(std::begin(f), std::end(f), apex) != std::end(f)) continue;
    const bool bottom = &f == &kFaces[0];
    // Cut the far face along the diagonal through its smallest id.
    int m = 0;
    for (int i = 1; i < 4; ++i)
      if (v[f[i]] < v[f[m]]) m = i;
    const int q0 = f[m], q1 = f[(m + 1) % 4], q2 = f[(m + 2) % 4], q3 = f[(m + 3) % 4];
    for (const auto& tri : {std::array<int, 3>{q0, q1, q2}, std::array<int, 3>{q0, q2, q3}}) {
      std::array<int32_t, 4> t{v[apex], v[tri[0]], v[tri[1]], v[tri[2]]};
      // Orient here so that the split never counts as an input reorientation
      // (ids out of range are left for build_mesh to report).
      const auto max_id = static_cast<int64_t>(vertex_count());
      const auto known = [&](int32_t id) { return id >= 0 && id < max_id; };
      if (known(t[0]) && known(t[1]) && known(t[2]) && known(t[3])) {
        const float* p[4] = {&xyz[3 * size_t(t[0])], &xyz[3 * size_t(t[1])], &xyz[3 * size_t(t[2])],
                             &xyz[3 * size_t(t[3])]};
        const double vol6 = tet_volume6(p[0], p[1], p[2], p[3]);
        double l = 0;  // longest edge, for what counts as flat
        for (int a = 0; a < 4; ++a)
          for (int b = a + 1; b < 4; ++b)
            for (int c = 0; c < 3; ++c) l = std::max(l, std::fabs(double(p[a][c]) - p[b][c]));
        if (std::fabs(vol6) > 1e-10 * l * l * l) ((vol6 > 0) != bottom ? positive : negative)++;
        if (vol6 < 0) std::swap(t[2], t[3]);
      }
      tets.insert(tets.end(), t.begin(), t.end());
      if (record >= 0) tet_record.push_back(record);
    }
  }
  // A convex (or mildly warped) hexahedron splits into six tetrahedra of its
  // own orientation; mixed orientations mean its faces cross.
  if (positive > 0 && negative > 0) twisted_hexahedra.push_back(int64_t(first_tet));
}

namespace {

std::string where(const RawMesh& raw, size_t tet) {
  std::ostringstream os;
  os << raw.source << ": cell " << tet;
  if (tet < raw.tet_record.size()) os << " (line " << raw.tet_record[tet] << ")";
  return os.str();
}

struct FaceRecord {
  int32_t mid, max;  // the two larger vertex ids (the smallest is the bucket)
  int32_t code;      // (tet << 2) | local face
};

// Sorted runs of equal faces: bucket by smallest id (counting sort), then sort
// each small bucket.  O(n) plus tiny sorts.
struct FaceTable {
  std::vector<size_t> start;  // bucket offsets, size V+1
  std::vector<FaceRecord> faces;
};

FaceTable face_table(const std::vector<PrayTet>& tets, size_t nverts) {
  FaceTable t;
  t.start.assign(nverts + 1, 0);
  auto face_ids = [&](const PrayTet& tet, int f, int32_t& lo, int32_t& mid, int32_t& hi) {
    int32_t a = tet.v[pray_face_local_vertex(f, 0)], b = tet.v[pray_face_local_vertex(f, 1)],
            c = tet.v[pray_face_local_vertex(f, 2)];
    if (a > b) std::swap(a, b);
    if (b > c) std::swap(b, c);
    if (a > b) std::swap(a, b);
    lo = a, mid = b, hi = c;
  };
  for (const auto& tet : tets)
    for (int f = 0; f < 4; ++f) {
      int32_t lo, mid, hi;
      face_ids(tet, f, lo, mid, hi);
      ++t.start[size_t(lo) + 1];
    }
  std::partial_sum(t.start.begin(), t.start.end(), t.start.begin());
  std::vector<size_t> fill(t.start.begin(), t.start.end() - 1);
  t.faces.resize(tets.size() * 4);
  for (size_t i = 0; i < tets.size(); ++i)
    for (int f = 0; f < 4; ++f) {
      int32_t lo, mid, hi;
      face_ids(tets[i], f, lo, mid, hi);
      t.faces[fill[size_t(lo)]++] = FaceRecord{mid, hi, int32_t(i << 2) | f};
    }
  for (size_t v = 0; v < nverts; ++v)
    std::sort(t.faces.begin() + std::ptrdiff_t(t.start[v]),
              t.faces.begin() + std::ptrdiff_t(t.start[v + 1]),
              [](const FaceRecord& a, const FaceRecord& b) {
                return a.mid != b.mid ? a.mid < b.mid
                                      : (a.max != b.max ? a.max < b.max : a.code < b.code);
              });
  return t;
}

// Calls fn(first, count) for every run of equal faces.
template <class Fn>
void for_each_face_run(const FaceTable& t, Fn&& fn) {
  const size_t nv = t.start.size() - 1;
  for (size_t v = 0; v < nv; ++v) {
    size_t i = t.start[v];
    const size_t end = t.start[v + 1];
    while (i < end) {
      size_t j = i + 1;
      while (j < end && t.faces[j].mid == t.faces[i].mid && t.faces[j].max == t.faces[i].max) ++j;
      fn(i, j - i);
      i = j;
    }
  }
}

// canon[i]: the smallest id of a vertex at vertex i's position (i itself for
// most); `coincident` counts the vertices that are not their own.
std::vector<int32_t> coincident_vertices(const std::vector<float>& xyz, int64_t& coincident) {
  const size_t nv = xyz.size() / 3;
  std::vector<int32_t> order(nv), canon(nv);
  for (size_t i = 0; i < nv; ++i) order[i] = int32_t(i), canon[i] = int32_t(i);
  const auto at = [&](int32_t i) { return &xyz[3 * size_t(i)]; };
  std::sort(order.begin(), order.end(), [&](int32_t a, int32_t b) {
    const float *p = at(a), *q = at(b);
    if (p[0] != q[0]) return p[0] < q[0];
    if (p[1] != q[1]) return p[1] < q[1];
    if (p[2] != q[2]) return p[2] < q[2];
    return a < b;
  });
  coincident = 0;
  for (size_t k = 1; k < nv; ++k) {
    const float *p = at(order[k - 1]), *q = at(order[k]);
    if (p[0] == q[0] && p[1] == q[1] && p[2] == q[2]) {
      canon[size_t(order[k])] = canon[size_t(order[k - 1])];
      ++coincident;
    }
  }
  return canon;
}

// 6 x the signed volume of face f of t (its outward order) with apex q.
double face_volume6(const std::vector<float>& xyz, const PrayTet& t, int f, int32_t q) {
  const auto at = [&](int32_t i) { return &xyz[3 * size_t(i)]; };
  return tet_volume6(at(t.v[pray_face_local_vertex(f, 0)]), at(t.v[pray_face_local_vertex(f, 1)]),
                     at(t.v[pray_face_local_vertex(f, 2)]), at(q));
}

// Meshes with fewer cells keep the file's numbering: their cell records
// (32 B each) fit in a core's L2 (1 MB) in any order.
constexpr size_t kSpatialOrderMinTets = 32768;

// The box of the vertices (3 floats each; at least one).
Bounds bounds_of(const std::vector<float>& xyz) {
  Bounds b;
  for (int k = 0; k < 3; ++k) b.lo[k] = b.hi[k] = xyz[size_t(k)];
  for (size_t i = 0; i < xyz.size(); i += 3)
    for (int k = 0; k < 3; ++k) {
      b.lo[k] = std::min(b.lo[k], double(xyz[i + size_t(k)]));
      b.hi[k] = std::max(b.hi[k], double(xyz[i + size_t(k)]));
    }
  return b;
}

// Morton code (bits of x, y, z interleaved, 21 each) of p quantised in b.
uint64_t morton_code(const double* p, const Bounds& b) {
  uint64_t code = 0;
  uint32_t q[3];
  for (int k = 0; k < 3; ++k) {
    const double span = b.hi[k] - b.lo[k];
    const double u = span > 0 ? (p[k] - b.lo[k]) / span : 0.0;
    q[k] = uint32_t(std::clamp(u, 0.0, 1.0) * double((1u << 21) - 1));
  }
  for (int bit = 20; bit >= 0; --bit)
    for (int k = 0; k < 3; ++k) code = (code << 1) | ((q[k] >> bit) & 1u);
  return code;
}

// Renumbers the vertices by the Morton code of their position and the cells
// by that of their centroid, so that a ray's walk from cell to neighbour
// reads nearby memory: files from mesh generators (Gmsh, TetGen) number
// cells in no spatial order (docs/benchmarks/throughput/NOTES.md has the
// gain).  `origin` follows the cells (messages keep naming the file's
// records).
void order_spatially(RawMesh& raw, std::vector<PrayTet>& tets, std::vector<size_t>& origin,
                     std::vector<int32_t>& renamed) {
  const size_t nv = raw.vertex_count();
  const Bounds b = bounds_of(raw.xyz);
  const auto sorted_by = [](const std::vector<uint64_t>& key) {
    std::vector<uint32_t> order(key.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = uint32_t(i);
    std::stable_sort(order.begin(), order.end(),
                     [&](uint32_t a, uint32_t c) { return key[a] < key[c]; });
    return order;
  };
  std::vector<uint64_t> key(nv);
  for (size_t i = 0; i < nv; ++i) {
    const double p[3] = {raw.xyz[3 * i], raw.xyz[3 * i + 1], raw.xyz[3 * i + 2]};
    key[i] = morton_code(p, b);
  }
  const std::vector<uint32_t> vorder = sorted_by(key);
  renamed.resize(nv);
  std::vector<float> xyz(raw.xyz.size()), scalar(raw.scalar.size());
  for (size_t n = 0; n < nv; ++n) {
    const size_t old = vorder[n];
    renamed[old] = int32_t(n);
    for (int k = 0; k < 3; ++k) xyz[3 * n + size_t(k)] = raw.xyz[3 * old + size_t(k)];
    if (!scalar.empty()) scalar[n] = raw.scalar[old];
  }
  raw.xyz.swap(xyz);
  raw.scalar.swap(scalar);
  key.resize(tets.size());
  for (size_t i = 0; i < tets.size(); ++i) {
    double c[3] = {0, 0, 0};
    for (int k = 0; k < 4; ++k) {
      tets[i].v[k] = renamed[size_t(tets[i].v[k])];
      for (int a = 0; a < 3; ++a) c[a] += 0.25 * raw.xyz[3 * size_t(tets[i].v[k]) + size_t(a)];
    }
    key[i] = morton_code(c, b);
  }
  const std::vector<uint32_t> torder = sorted_by(key);
  std::vector<PrayTet> t2(tets.size());
  std::vector<size_t> o2(origin.size());
  for (size_t n = 0; n < torder.size(); ++n) {
    t2[n] = tets[torder[n]];
    o2[n] = origin[torder[n]];
  }
  tets.swap(t2);
  origin.swap(o2);
}

// The scalar's range and its normalisation into the mesh: vertex values in
// mesh order (or none), cell data as a value per mesh tet (or none).
void normalise_scalars(TetMesh& mesh, const std::vector<float>& vertex_values,
                       const std::vector<float>& tet_values, const BuildOptions& options) {
  double smin = 0, smax = 0;
  const std::vector<float>& values = tet_values.empty() ? vertex_values : tet_values;
  if (!values.empty()) {
    auto mm = std::minmax_element(values.begin(), values.end());
    smin = *mm.first, smax = *mm.second;
  }
  mesh.scalar_min = smin, mesh.scalar_max = smax;
  // A constant field (or none) in the middle of the transfer function, so
  // that the geometry shows.
  if (options.has_range)
    smin = options.range_lo, smax = options.range_hi;
  else if (!(smax > smin))
    smin -= 0.5, smax += 0.5;
  mesh.range_lo = smin, mesh.range_hi = smax;
  const double srange = smax > smin ? smax - smin : 1.0;
  // Outside [0, 1] the transfer function holds its end values; a value far
  // outside (--range 0,1e-37 over values near 1: 1e37) is held at
  // kHeldRanges ranges beyond, where float still holds the integrators'
  // products and table positions (unheld, they overflowed: every ray lost).
  constexpr double kHeldRanges = 1048576;
  int64_t held = 0;
  const auto normalised = [&](double v) {
    const double s = (v - smin) / srange;
    if (std::fabs(s - 0.5) <= kHeldRanges) return float(s);
    ++held;
    return float(s < 0.5 ? -kHeldRanges : 1 + kHeldRanges);
  };
  mesh.tet_scalar.resize(tet_values.size());
  for (size_t i = 0; i < tet_values.size(); ++i) mesh.tet_scalar[i] = normalised(tet_values[i]);
  // No field at all: every vertex at s = 0.5 (cell data leaves them at 0).
  const float none = tet_values.empty() ? 0.5f : 0.0f;
  for (size_t i = 0; i < mesh.vertices.size(); ++i)
    mesh.vertices[i].s = vertex_values.empty() ? none : normalised(vertex_values[i]);
  static std::once_flag warned;  // once a run, not once a frame of a series
  if (held > 0 && options.has_range)
    std::call_once(warned, [&] {
      log_warning(mesh.source + ": " + std::to_string(held) +
                  " scalar value(s) lie more than 2^20 times the width of --range " +
                  text::format_real(options.range_lo) + "," + text::format_real(options.range_hi) +
                  " outside it (the values span [" + text::format_real(mesh.scalar_min) + ", " +
                  text::format_real(mesh.scalar_max) +
                  "]): held there, they take the transfer function's end colours");
    });
}

}  // namespace

uint64_t next_mesh_id() {
  static std::atomic<uint64_t> next{1};
  return next++;
}

namespace {

// build_mesh's passes, in the order it runs them.

// The raw arrays' shapes and values: whole records, counts that fit 32-bit
// ids, finite coordinates and scalars.
void check_arrays(const RawMesh& raw) {
  const size_t nv = raw.vertex_count();
  if (raw.xyz.size() % 3 != 0 || raw.tets.size() % 4 != 0)
    throw InputError(raw.source + ": internal: ragged vertex or cell arrays");
  if (!raw.scalar.empty() && raw.scalar.size() != nv)
    throw InputError(raw.source + ": " + std::to_string(raw.scalar.size()) + " scalar values for " +
                     std::to_string(nv) + " vertices");
  if (nv == 0) throw InputError(raw.source + ": no vertices");
  if (raw.tets.empty()) throw InputError(raw.source + ": no tetrahedra");
  if (nv > size_t(INT32_MAX) || raw.tet_count() > size_t(INT32_MAX >> 2))
    throw InputError(raw.source + ": too large for 32-bit ids (" + std::to_string(nv) +
                     " vertices, " + std::to_string(raw.tet_count()) + " tetrahedra)");

  for (size_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(raw.xyz[3 * i + size_t(k)]))
        throw InputError(raw.source + ": vertex " + std::to_string(i) +
                         ": coordinate is not finite (NaN or Inf)");
  for (size_t i = 0; i < raw.scalar.size(); ++i)
    if (!std::isfinite(raw.scalar[i]))
      throw InputError(raw.source + ": vertex " + std::to_string(i) +
                       ": scalar is not finite (NaN or Inf)");
  if (!raw.cell_scalar.empty() && raw.cell_scalar.size() != raw.tet_count())
    throw InputError(raw.source + ": " + std::to_string(raw.cell_scalar.size()) +
                     " cell scalar values for " + std::to_string(raw.tet_count()) + " tetrahedra");
  for (size_t i = 0; i < raw.cell_scalar.size(); ++i)
    if (!std::isfinite(raw.cell_scalar[i]))
      throw InputError(raw.source + ": cell " + std::to_string(i) +
                       ": scalar is not finite (NaN or Inf)");
}

// The tets of twisted hexahedra (add_hexahedron), marked: refused, or
// dropped with --repair.
std::vector<char> twisted_cells(const RawMesh& raw, const BuildOptions& options, MeshReport& rep) {
  std::vector<char> twisted(raw.tet_count(), 0);
  rep.twisted_hexahedra = int64_t(raw.twisted_hexahedra.size());
  for (const int64_t first : raw.twisted_hexahedra) {
    if (!options.repair && !options.lenient)
      throw InputError(where(raw, size_t(first)) +
                       ": a twisted hexahedron (its faces cross: the tetrahedra it splits into "
                       "overlap); --repair drops such cells");
    for (int64_t k = first; k < first + 6 && k < int64_t(twisted.size()); ++k)
      twisted[size_t(k)] = 1;
  }
  return twisted;
}

// What is wrong with cell t ("" when nothing): a repeated vertex, or zero
// volume relative to the cell's size (slivers above it are fine: the
// traversal is robust to them; exactly flat cells are not).  A negatively
// oriented cell is turned (its last two vertices swapped) and counted.
std::string orient_cell(const std::vector<float>& xyz, PrayTet& t, MeshReport& rep) {
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b)
      if (t.v[a] == t.v[b]) return "repeated vertex " + std::to_string(t.v[a]);
  const float* p[4];
  double lmax = 0;
  for (int k = 0; k < 4; ++k) p[k] = &xyz[3 * size_t(t.v[k])];
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b) {
      double l2 = 0;
      for (int c = 0; c < 3; ++c) l2 += (double(p[a][c]) - p[b][c]) * (double(p[a][c]) - p[b][c]);
      lmax = std::max(lmax, std::sqrt(l2));
    }
  const double vol6 = tet_volume6(p[0], p[1], p[2], p[3]);
  if (std::fabs(vol6) <= 1e-10 * lmax * lmax * lmax) return "zero volume (degenerate tetrahedron)";
  if (vol6 < 0) {
    std::swap(t.v[2], t.v[3]);
    ++rep.reoriented_tets;
  }
  return "";
}

// The cells kept, oriented, into `tets`, each one's raw index into `origin`
// (messages name the file's records): vertex ids in range, merged into
// `canon` with --repair; degenerate cells refused, dropped with --repair, or
// kept (lenient); twisted ones dropped with --repair.
void valid_cells(const RawMesh& raw, const std::vector<int32_t>& canon,
                 const std::vector<char>& twisted, const BuildOptions& options, MeshReport& rep,
                 std::vector<PrayTet>& tets, std::vector<size_t>& origin) {
  const size_t nv = raw.vertex_count();
  tets.reserve(raw.tet_count());
  origin.reserve(raw.tet_count());
  for (size_t i = 0; i < raw.tet_count(); ++i) {
    PrayTet t{};
    for (int k = 0; k < 4; ++k) {
      const int32_t id = raw.tets[4 * i + size_t(k)];
      if (id < 0 || size_t(id) >= nv)
        throw InputError(where(raw, i) + ": vertex index " + std::to_string(id) +
                         " out of range [0, " + std::to_string(nv) + ")");
      t.v[k] = options.repair ? canon[size_t(id)] : id;
      t.n[k] = -1;
    }
    if (options.repair && twisted[i]) {
      ++rep.dropped_tets;
      continue;
    }
    const std::string problem = orient_cell(raw.xyz, t, rep);
    if (!problem.empty()) {
      ++rep.degenerate_tets;
      if (!options.repair && !options.lenient)
        throw InputError(where(raw, i) + ": " + problem + "; --repair drops such cells");
      if (options.repair) {
        ++rep.dropped_tets;
        continue;
      }
    }
    tets.push_back(t);
    origin.push_back(i);
  }
  if (rep.merged_vertices > 0)
    log_warning(raw.source + ": merged " + std::to_string(rep.merged_vertices) +
                " coincident vertices (--repair)");
  if (rep.dropped_tets > 0)
    log_warning(raw.source + ": dropped " + std::to_string(rep.dropped_tets) +
                " degenerate or twisted cells (--repair)");
  if (tets.empty()) throw InputError(raw.source + ": no valid tetrahedra left");
}

// What a pass of link_cells found wrong with the faces.
struct FaceProblems {
  int64_t non_manifold = 0;  // faces shared by more than two cells
  size_t first_bad = SIZE_MAX;
  int64_t folded_faces = 0;  // linked faces with both cells on one side
  size_t first_fold = SIZE_MAX;
  std::vector<char> folded;  // the cells of those faces (empty: none)
  std::vector<char> drop;    // with --repair: the cells to drop before linking again
};

// Links every two cells that share a face (adjacency by face hashing).  At
// a face of more than two cells the first two are linked; with --repair the
// others are marked to drop.
void link_shared_faces(std::vector<PrayTet>& tets, size_t nv, bool repair, FaceProblems& p) {
  const FaceTable table = face_table(tets, nv);
  const auto link = [&](size_t first) {
    const int32_t a = table.faces[first].code, b = table.faces[first + 1].code;
    tets[size_t(a >> 2)].n[a & 3] = b;
    tets[size_t(b >> 2)].n[b & 3] = a;
  };
  for_each_face_run(table, [&](size_t first, size_t count) {
    if (count == 2) {
      link(first);
    } else if (count > 2) {
      ++p.non_manifold;
      if (p.first_bad == SIZE_MAX) p.first_bad = size_t(table.faces[first].code >> 2);
      link(first);
      if (repair) {
        if (p.drop.empty()) p.drop.assign(tets.size(), 0);
        for (size_t k = first + 2; k < first + count; ++k)
          p.drop[size_t(table.faces[k].code >> 2)] = 1;
      }
    }
  });
}

// Folded cells: two cells on the same side of their shared face overlap
// (the face passes topology checks, but a ray crossing it walks into a cell
// it is not in, and gets lost).  Each linked face once; with --repair the
// cell across it is marked to drop.
void find_folded_cells(const std::vector<float>& xyz, const std::vector<PrayTet>& tets, bool repair,
                       FaceProblems& p) {
  for (size_t i = 0; i < tets.size(); ++i)
    for (int f = 0; f < 4; ++f) {
      const int32_t n = tets[i].n[f];
      if (n < 0 || size_t(n >> 2) <= i) continue;
      const PrayTet& other = tets[size_t(n >> 2)];
      const double mine = face_volume6(xyz, tets[i], f, tets[i].v[f]);
      const double theirs = face_volume6(xyz, tets[i], f, other.v[n & 3]);
      if ((mine > 0) != (theirs > 0)) continue;
      if (p.folded.empty()) p.folded.assign(tets.size(), 0);
      p.folded[i] = p.folded[size_t(n >> 2)] = 1;
      ++p.folded_faces;
      if (p.first_fold == SIZE_MAX) p.first_fold = size_t(n >> 2);
      if (repair) {
        if (p.drop.empty()) p.drop.assign(tets.size(), 0);
        p.drop[size_t(n >> 2)] = 1;
      }
    }
}

// The cells not marked in `drop`, unlinked for the next pass.
void drop_cells(const std::vector<char>& drop, std::vector<PrayTet>& tets,
                std::vector<size_t>& origin, MeshReport& rep) {
  std::vector<PrayTet> kept;
  std::vector<size_t> kept_origin;
  for (size_t i = 0; i < tets.size(); ++i) {
    if (drop[i]) {
      ++rep.dropped_tets;
      continue;
    }
    PrayTet t = tets[i];
    for (int k = 0; k < 4; ++k) t.n[k] = -1;
    kept.push_back(t);
    kept_origin.push_back(origin[i]);
  }
  tets.swap(kept);
  origin.swap(kept_origin);
}

// Adjacency: every shared face linked (PrayTet::n).  Non-manifold faces and
// folded cells are refused; with --repair their extra cells are dropped and
// the rest linked again until none is left; lenient (pray info) counts them.
// The report counts what the first pass found.
void link_cells(const RawMesh& raw, const BuildOptions& options, MeshReport& rep,
                std::vector<PrayTet>& tets, std::vector<size_t>& origin) {
  for (int pass = 0;; ++pass) {
    FaceProblems p;
    link_shared_faces(tets, raw.vertex_count(), options.repair, p);
    find_folded_cells(raw.xyz, tets, options.repair, p);
    if (pass == 0) {
      rep.non_manifold_faces = p.non_manifold;
      for (const char c : p.folded) rep.folded_tets += c;
    }
    if ((p.non_manifold == 0 && p.folded_faces == 0) || options.lenient) return;
    if (!options.repair && p.non_manifold > 0)
      throw InputError(
          where(raw, origin[p.first_bad]) + ": a face is shared by more than two cells (" +
          std::to_string(p.non_manifold) + " such faces); --repair drops the extra cells");
    if (!options.repair)
      throw InputError(where(raw, origin[p.first_fold]) +
                       ": a folded cell: it lies on the same side of a face as the neighbour "
                       "across it (" +
                       std::to_string(p.folded_faces) +
                       " such faces; rays through them get lost); --repair drops one cell of each");
    drop_cells(p.drop, tets, origin, rep);
    log_warning(raw.source + ": dropped cells at " + std::to_string(p.non_manifold) +
                " non-manifold and " + std::to_string(p.folded_faces) + " folded faces (--repair)");
  }
}

// The faces with no neighbour, as face codes.
std::vector<int32_t> boundary_faces(const std::vector<PrayTet>& tets) {
  std::vector<int32_t> faces;
  for (size_t i = 0; i < tets.size(); ++i)
    for (int f = 0; f < 4; ++f)
      if (tets[i].n[f] < 0) faces.push_back(int32_t(i << 2) | f);
  return faces;
}

// Boundary faces at the same three positions as another (a crack), by
// positions, not ids: the vertices may have been renumbered since.
int64_t coincident_boundary_faces(const std::vector<float>& xyz, const std::vector<PrayTet>& tets,
                                  const std::vector<int32_t>& faces) {
  using Corner = std::array<float, 3>;
  std::vector<std::array<Corner, 3>> keys;
  keys.reserve(faces.size());
  for (const int32_t code : faces) {
    const PrayTet& t = tets[size_t(code >> 2)];
    std::array<Corner, 3> k{};
    for (int c = 0; c < 3; ++c) {
      const float* p = &xyz[3 * size_t(t.v[pray_face_local_vertex(code & 3, c)])];
      k[size_t(c)] = {p[0], p[1], p[2]};
    }
    std::sort(k.begin(), k.end());
    keys.push_back(k);
  }
  std::sort(keys.begin(), keys.end());
  int64_t coincident = 0;
  for (size_t i = 0; i < keys.size();) {
    size_t j = i + 1;
    while (j < keys.size() && keys[j] == keys[i]) ++j;
    if (j - i > 1) coincident += int64_t(j - i);
    i = j;
  }
  return coincident;
}

// The render-ready vertices, their bounds and radius, and the normalised
// scalar: of the vertices, or of the kept tets for cell data (the tets
// follow `origin`).
void set_vertices(TetMesh& mesh, const RawMesh& raw, const std::vector<size_t>& origin,
                  const BuildOptions& options) {
  const size_t nv = raw.vertex_count();
  mesh.vertices.resize(nv);
  for (size_t i = 0; i < nv; ++i) {
    Vertex& v = mesh.vertices[i];
    v.x = raw.xyz[3 * i], v.y = raw.xyz[3 * i + 1], v.z = raw.xyz[3 * i + 2];
  }
  std::vector<float> tet_values;
  if (!raw.cell_scalar.empty()) {
    tet_values.resize(origin.size());
    for (size_t i = 0; i < origin.size(); ++i) tet_values[i] = raw.cell_scalar[origin[i]];
  }
  normalise_scalars(mesh, raw.scalar, tet_values, options);
  const Bounds b = bounds_of(raw.xyz);
  mesh.bounds = b;
  const auto c = b.center();
  double r2 = 0;
  for (const auto& v : mesh.vertices) {
    const double dx = v.x - c[0], dy = v.y - c[1], dz = v.z - c[2];
    r2 = std::max(r2, dx * dx + dy * dy + dz * dz);
  }
  mesh.radius = std::sqrt(r2);
}

// The numbering build_mesh chose: `renamed` (empty: the file's kept) and
// each mesh tet's raw index.
void fill_map(BuildMap& map, std::vector<int32_t> renamed, std::vector<size_t> origin, size_t nv) {
  map.vertex = std::move(renamed);
  if (map.vertex.empty()) {
    map.vertex.resize(nv);
    for (size_t i = 0; i < nv; ++i) map.vertex[i] = int32_t(i);
  }
  map.tet = std::move(origin);
}

}  // namespace

TetMesh build_mesh(RawMesh raw, const BuildOptions& options, BuildMap* map) {
  check_arrays(raw);
  TetMesh mesh;
  mesh.id = next_mesh_id();
  mesh.source = raw.source;
  mesh.field = raw.field;
  MeshReport& rep = mesh.report;

  // Coincident vertices: a crack (two cells meeting at a face with vertices
  // of their own) renders right, but is counted; --repair merges them.
  const std::vector<int32_t> canon = coincident_vertices(raw.xyz, rep.coincident_vertices);
  if (options.repair) rep.merged_vertices = rep.coincident_vertices;
  const std::vector<char> twisted = twisted_cells(raw, options, rep);
  std::vector<PrayTet> tets;
  std::vector<size_t> origin;  // raw index of each kept tet, for messages
  valid_cells(raw, canon, twisted, options, rep, tets, origin);
  std::vector<int32_t> renamed;  // raw vertex -> mesh vertex, when renumbered
  if (!raw.spatially_ordered && tets.size() >= kSpatialOrderMinTets)
    order_spatially(raw, tets, origin, renamed);
  link_cells(raw, options, rep, tets, origin);

  mesh.external_faces = boundary_faces(tets);
  if (rep.coincident_vertices > 0)
    rep.coincident_faces = coincident_boundary_faces(raw.xyz, tets, mesh.external_faces);
  set_vertices(mesh, raw, origin, options);
  mesh.tets = std::move(tets);
  if (map) fill_map(*map, std::move(renamed), std::move(origin), raw.vertex_count());
  return mesh;
}

void check_build_memory(const RawMesh& raw) {
  check_memory(raw.source, "building it",
               estimate_build_memory(int64_t(raw.vertex_count()), int64_t(raw.tet_count())),
               available_memory());
}

uint64_t estimate_build_memory(int64_t vertices, int64_t tets) {
  // Per tet: raw ids and source line (16 + 8), PrayTet (32), its origin (8)
  // and 4 face records (48).  Per vertex: raw position and scalar (16), the
  // face table's bucket offsets and fill cursors (16), the Vertex (16).
  return saturating_add(saturating_bytes(double(std::max<int64_t>(tets, 0)), 112),
                        saturating_bytes(double(std::max<int64_t>(vertices, 0)), 48));
}

void replace_scalars(TetMesh& mesh, const BuildMap& map, const RawMesh& raw,
                     const BuildOptions& options) {
  if (map.vertex.size() != raw.vertex_count() || map.vertex.size() != mesh.vertices.size() ||
      map.tet.size() != mesh.tets.size())
    throw InputError(raw.source + ": internal: the scalars are not of the mesh built before");
  if ((!raw.scalar.empty() && raw.scalar.size() != raw.vertex_count()) ||
      (!raw.cell_scalar.empty() && raw.cell_scalar.size() != raw.tet_count()))
    throw InputError(raw.source + ": scalar values do not match the vertices or cells");
  for (const float v : raw.scalar)
    if (!std::isfinite(v)) throw InputError(raw.source + ": a scalar is not finite (NaN or Inf)");
  for (const float v : raw.cell_scalar)
    if (!std::isfinite(v)) throw InputError(raw.source + ": a scalar is not finite (NaN or Inf)");
  std::vector<float> vertex_values, tet_values;
  if (!raw.scalar.empty()) {
    vertex_values.resize(raw.scalar.size());
    for (size_t i = 0; i < raw.scalar.size(); ++i)
      vertex_values[size_t(map.vertex[i])] = raw.scalar[i];
  }
  if (!raw.cell_scalar.empty()) {
    tet_values.resize(mesh.tets.size());
    for (size_t t = 0; t < mesh.tets.size(); ++t) tet_values[t] = raw.cell_scalar[map.tet[t]];
  }
  normalise_scalars(mesh, vertex_values, tet_values, options);
  mesh.field = raw.field;
  mesh.source = raw.source;
  mesh.id = next_mesh_id();
}

}  // namespace pray
