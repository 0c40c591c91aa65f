#include "mesh/submesh.h"

#include <algorithm>
#include <stdexcept>
#include <thread>

#include "util/parallel.h"

namespace pray {
namespace {

// The new index of every kept tet without an array of the mesh's size (a
// 5 M-tet mesh's 20 MB of fresh pages cost more than the work): the mask's
// bits and the kept count before each 64-bit word; index(i) = before[i / 64]
// + the kept bits of its word below bit i % 64.
class KeptRank {
 public:
  explicit KeptRank(const TetBits& bits) : bits_(bits), before_(bits.size() + 1, 0) {
    for (size_t w = 0; w < bits.size(); ++w)
      before_[w + 1] = before_[w] + uint32_t(__builtin_popcountll(bits[w]));
  }
  size_t kept() const { return before_.back(); }
  uint32_t before(size_t word) const { return before_[word]; }
  bool kept(size_t i) const { return (bits_[i >> 6] >> (i & 63)) & 1; }
  int32_t index(size_t i) const {
    const uint64_t below = bits_[i >> 6] & ((uint64_t(1) << (i & 63)) - 1);
    return int32_t(before_[i >> 6] + uint32_t(__builtin_popcountll(below)));
  }

 private:
  const TetBits& bits_;
  std::vector<uint32_t> before_;
};

}  // namespace

size_t kept_tets(const TetBits& keep) {
  size_t kept = 0;
  for (const uint64_t w : keep) kept += size_t(__builtin_popcountll(w));
  return kept;
}

TetMesh submesh(const TetMesh& mesh, const TetBits& keep) {
  const size_t n = mesh.tets.size();
  if (keep.size() != (n + 63) / 64) throw std::logic_error("submesh: one bit per tet");
  if (n % 64 != 0 && (keep.back() >> (n % 64)) != 0)
    throw std::logic_error("submesh: bits past the last tet");
  if (n > size_t(INT32_MAX >> 2)) throw std::length_error("submesh: too many tets");
  TetMesh out;
  out.id = next_mesh_id();
  out.source = mesh.source;
  out.field = mesh.field;
  out.vertices = mesh.vertices;
  out.bounds = mesh.bounds;
  out.radius = mesh.radius;
  out.scalar_min = mesh.scalar_min;
  out.scalar_max = mesh.scalar_max;
  out.report = mesh.report;
  // Chunks of mask words on threads: each copies its kept tets into their
  // places (their rank among the kept), visiting only the set bits, and
  // collects its boundary faces, joined in chunk order.  The result is the
  // same for any chunk count: the kept tets in their input order.
  const size_t words = keep.size();
  const size_t chunks =
      n < 200000 ? 1 : std::max<size_t>(1, std::min(8u, std::thread::hardware_concurrency()));
  const KeptRank rank(keep);
  out.tets.resize(rank.kept());
  const bool cells = !mesh.tet_scalar.empty();  // cell data
  if (cells) out.tet_scalar.resize(rank.kept());
  std::vector<std::vector<int32_t>> faces(chunks);
  const size_t per = (words + chunks - 1) / chunks;
  run_on_threads(chunks, [&](size_t c) {
    for (size_t w = c * per; w < std::min(words, (c + 1) * per); ++w) {
      int32_t at = int32_t(rank.before(w));
      for (uint64_t bits = keep[w]; bits != 0; bits &= bits - 1, ++at) {
        const size_t i = w * 64 + size_t(__builtin_ctzll(bits));
        PrayTet t = mesh.tets[i];
        for (int f = 0; f < 4; ++f) {
          const int32_t nb = t.n[f];
          // across face f: (neighbour << 2) | its local face, or -1
          t.n[f] = nb >= 0 && rank.kept(size_t(nb >> 2))
                       ? (rank.index(size_t(nb >> 2)) << 2) | (nb & 3)
                       : -1;
          if (t.n[f] < 0) faces[c].push_back((at << 2) | f);
        }
        out.tets[size_t(at)] = t;
        if (cells) out.tet_scalar[size_t(at)] = mesh.tet_scalar[i];
      }
    }
  });
  size_t total = 0;
  for (const auto& f : faces) total += f.size();
  out.external_faces.reserve(total);
  for (const auto& f : faces)
    out.external_faces.insert(out.external_faces.end(), f.begin(), f.end());
  return out;
}

}  // namespace pray
