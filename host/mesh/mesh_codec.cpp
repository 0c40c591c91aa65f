#include "mesh/mesh_codec.h"

#include "util/wire.h"

namespace pray {
namespace {

constexpr uint32_t kMeshMagic = 0x48534d50;  // "PMSH"

}  // namespace

std::vector<uint8_t> encode_mesh(const TetMesh& m) {
  std::vector<uint8_t> out;
  out.reserve(m.bytes() + 256);
  wire::Writer w(out);
  w.u32(kMeshMagic);
  w.str(m.source), w.str(m.field);
  for (int k = 0; k < 3; ++k) w.f64(m.bounds.lo[size_t(k)]), w.f64(m.bounds.hi[size_t(k)]);
  w.f64(m.radius), w.f64(m.scalar_min), w.f64(m.scalar_max), w.f64(m.range_lo), w.f64(m.range_hi);
  w.i64(m.report.reoriented_tets), w.i64(m.report.degenerate_tets);
  w.i64(m.report.non_manifold_faces), w.i64(m.report.dropped_tets);
  w.u64(m.vertices.size());
  for (const auto& v : m.vertices) w.f32(v.x), w.f32(v.y), w.f32(v.z), w.f32(v.s);
  w.u64(m.tets.size());
  for (const auto& t : m.tets)
    for (int k = 0; k < 4; ++k) w.i32(t.v[k]), w.i32(t.n[k]);
  w.u64(m.external_faces.size());
  for (const int32_t f : m.external_faces) w.i32(f);
  w.u64(m.tet_scalar.size());
  for (const float s : m.tet_scalar) w.f32(s);
  return out;
}

TetMesh decode_mesh(const uint8_t* data, size_t size) {
  wire::Reader r(data, size, "mesh");
  if (r.u32() != kMeshMagic) r.fail("wrong message kind");
  TetMesh m;
  m.source = r.str(), m.field = r.str();
  for (int k = 0; k < 3; ++k) m.bounds.lo[size_t(k)] = r.f64(), m.bounds.hi[size_t(k)] = r.f64();
  m.radius = r.f64(), m.scalar_min = r.f64(), m.scalar_max = r.f64();
  m.range_lo = r.f64(), m.range_hi = r.f64();
  m.report.reoriented_tets = r.i64(), m.report.degenerate_tets = r.i64();
  m.report.non_manifold_faces = r.i64(), m.report.dropped_tets = r.i64();
  auto count = [&](size_t record) {
    const uint64_t n = r.u64();
    if (n > r.left() / record) r.fail("count past the end");
    return size_t(n);
  };
  m.vertices.resize(count(16));
  for (auto& v : m.vertices) v.x = r.f32(), v.y = r.f32(), v.z = r.f32(), v.s = r.f32();
  m.tets.resize(count(32));
  for (auto& t : m.tets)
    for (int k = 0; k < 4; ++k) t.v[k] = r.i32(), t.n[k] = r.i32();
  m.external_faces.resize(count(4));
  for (auto& f : m.external_faces) f = r.i32();
  m.tet_scalar.resize(count(4));
  for (auto& s : m.tet_scalar) s = r.f32();
  if (r.left()) r.fail("trailing bytes");
  if (!m.tet_scalar.empty() && m.tet_scalar.size() != m.tets.size())
    r.fail("cell scalars do not match the tetrahedra");
  // The broadcast mesh is trusted content from rank 0, but ids must still be
  // in range before any kernel indexes with them.
  for (const auto& t : m.tets)
    for (int k = 0; k < 4; ++k) {
      if (t.v[k] < 0 || size_t(t.v[k]) >= m.vertices.size()) r.fail("vertex id out of range");
      if (t.n[k] < -1 || (t.n[k] >= 0 && size_t(t.n[k] >> 2) >= m.tets.size()))
        r.fail("neighbour out of range");
    }
  for (const int32_t f : m.external_faces)
    if (f < 0 || size_t(f >> 2) >= m.tets.size()) r.fail("boundary face out of range");
  static uint64_t next = uint64_t(1) << 62;  // ids distinct from build_mesh's
  m.id = next++;
  return m;
}

}  // namespace pray
