#include "cluster/messages.h"

#include "util/wire.h"

namespace pray {
namespace {

constexpr uint32_t kPlanMagic = 0x4e4c5050;    // "PPLN"
constexpr uint32_t kResultMagic = 0x53455250;  // "PRES"

void put_tile(wire::Writer& w, const Tile& t) {
  w.i32(t.x0), w.i32(t.y0), w.i32(t.x1), w.i32(t.y1);
}
Tile get_tile(wire::Reader& r) {
  Tile t;
  t.x0 = r.i32(), t.y0 = r.i32(), t.x1 = r.i32(), t.y1 = r.i32();
  return t;
}

void expect_magic(wire::Reader& r, uint32_t magic) {
  if (r.u32() != magic) r.fail("wrong message kind");
}

// Every count of FrameCounters, then its device reports: the whole struct,
// so that what a rank counted reaches the master's FrameCounters::add.
void put_counters(wire::Writer& w, const FrameCounters& c) {
  for (const int64_t v : {c.rays, c.steps, c.lost_rays, c.degenerate_rays, c.terminated_rays,
                          c.cheap_pieces, c.exact_pieces, c.entries, c.split_regions})
    w.i64(v);
  w.f64(c.error_bound);
  w.f64(c.rotation_ms), w.f64(c.projection_ms), w.f64(c.render_ms);
  w.u32(uint32_t(c.devices.size()));
  for (const auto& d : c.devices) {
    w.i32(d.rank), w.i32(d.device), w.i32(d.tiles);
    w.f64(d.estimated_cost), w.f64(d.projection_ms), w.f64(d.render_ms);
    w.i64(d.steps);
  }
}
FrameCounters get_counters(wire::Reader& r) {
  FrameCounters c;
  for (int64_t* v : {&c.rays, &c.steps, &c.lost_rays, &c.degenerate_rays, &c.terminated_rays,
                     &c.cheap_pieces, &c.exact_pieces, &c.entries, &c.split_regions}) {
    *v = r.i64();
    if (*v < 0) r.fail("negative count");
  }
  c.error_bound = r.f64();
  if (!(c.error_bound >= 0)) r.fail("negative error bound");
  c.rotation_ms = r.f64(), c.projection_ms = r.f64(), c.render_ms = r.f64();
  c.devices.resize(r.count(44));
  for (auto& d : c.devices) {
    d.rank = r.i32(), d.device = r.i32(), d.tiles = r.i32();
    d.estimated_cost = r.f64(), d.projection_ms = r.f64(), d.render_ms = r.f64();
    d.steps = r.i64();
  }
  return c;
}

}  // namespace

std::vector<uint8_t> encode_plan(const RankPlan& p) {
  std::vector<uint8_t> out;
  wire::Writer w(out);
  w.u32(kPlanMagic);
  w.i32(p.frame);
  w.u8(p.done ? 1 : 0);
  const Camera& cam = p.camera;
  w.f64(cam.angles.rx), w.f64(cam.angles.ry), w.f64(cam.angles.rz);
  for (int col = 0; col < 3; ++col)
    for (int row = 0; row < 3; ++row) w.f64(cam.rotation[col][row]);
  w.f64(cam.center.x), w.f64(cam.center.y), w.f64(cam.center.z);
  w.f64(cam.scale), w.f64(cam.origin_x), w.f64(cam.origin_y);
  w.i32(cam.width), w.i32(cam.height);
  w.u8(cam.perspective ? 1 : 0);
  w.f64(cam.depth_scale);
  w.u32(uint32_t(p.tiles.size()));
  for (const auto& t : p.tiles) put_tile(w, t);
  w.u32(uint32_t(p.device_tiles.size()));
  for (const auto& list : p.device_tiles) {
    w.u32(uint32_t(list.size()));
    for (const int t : list) w.i32(t);
  }
  w.u32(uint32_t(p.quadtree.nodes.size()));
  for (const auto& n : p.quadtree.nodes) {
    put_tile(w, n.rect);
    for (const int c : n.child) w.i32(c);
    w.i32(n.tile);
  }
  w.i32(p.cell_side);
  return out;
}

RankPlan decode_plan(const uint8_t* data, size_t size) {
  wire::Reader r(data, size, "plan");
  expect_magic(r, kPlanMagic);
  RankPlan p;
  p.frame = r.i32();
  p.done = r.u8() != 0;
  Camera& cam = p.camera;
  cam.angles.rx = r.f64(), cam.angles.ry = r.f64(), cam.angles.rz = r.f64();
  for (int col = 0; col < 3; ++col)
    for (int row = 0; row < 3; ++row) cam.rotation[col][row] = r.f64();
  cam.center.x = r.f64(), cam.center.y = r.f64(), cam.center.z = r.f64();
  cam.scale = r.f64(), cam.origin_x = r.f64(), cam.origin_y = r.f64();
  cam.width = r.i32(), cam.height = r.i32();
  cam.perspective = r.u8() != 0;
  cam.depth_scale = r.f64();
  p.tiles.resize(r.count(16));
  for (auto& t : p.tiles) t = get_tile(r);
  p.device_tiles.resize(r.count(4));
  for (auto& list : p.device_tiles) {
    list.resize(r.count(4));
    for (auto& t : list) {
      t = r.i32();
      if (t < 0 || size_t(t) >= p.tiles.size()) r.fail("tile index out of range");
    }
  }
  // A tree, numbered parents first: every child index is past its parent's
  // and names one node once, so that a walk of it ends (a node that is its
  // own child, or a cycle, made restrict_quadtree append forever; a node
  // with two parents, a DAG, can double the walk at every level).
  p.quadtree.nodes.resize(r.count(36));
  std::vector<char> has_parent(p.quadtree.nodes.size(), 0);
  for (size_t i = 0; i < p.quadtree.nodes.size(); ++i) {
    auto& n = p.quadtree.nodes[i];
    n.rect = get_tile(r);
    for (int& c : n.child) {
      c = r.i32();
      if (c < -1 || c >= int(p.quadtree.nodes.size())) r.fail("quadtree child out of range");
      if (c == -1) continue;
      if (size_t(c) <= i) r.fail("quadtree child not after its parent");
      if (has_parent[size_t(c)]) r.fail("quadtree node with two parents");
      has_parent[size_t(c)] = 1;
    }
    n.tile = r.i32();
    if (n.tile < -1 || n.tile >= int(p.tiles.size())) r.fail("quadtree tile out of range");
  }
  p.cell_side = r.i32();
  if (p.cell_side < 1 || p.cell_side > (1 << 16)) r.fail("cell side out of range");
  if (r.left()) r.fail("trailing bytes");
  return p;
}

std::vector<uint8_t> encode_result(const RankResult& res) {
  std::vector<uint8_t> out;
  wire::Writer w(out);
  w.u32(kResultMagic);
  w.i32(res.frame), w.i32(res.rank);
  put_counters(w, res.counters);
  w.f64(res.times.wait_ms), w.f64(res.times.render_ms), w.f64(res.times.encode_ms);
  w.f64(res.times.send_ms);
  w.u64(res.spans.size());
  out.insert(out.end(), res.spans.begin(), res.spans.end());
  out.insert(out.end(), res.cells.begin(), res.cells.end());
  return out;
}

RankResult decode_result_in_place(const uint8_t* data, size_t size, ByteView& spans,
                                  ByteView& cells) {
  wire::Reader r(data, size, "result");
  expect_magic(r, kResultMagic);
  RankResult res;
  res.frame = r.i32(), res.rank = r.i32();
  res.counters = get_counters(r);
  res.times.wait_ms = r.f64(), res.times.render_ms = r.f64(), res.times.encode_ms = r.f64();
  res.times.send_ms = r.f64();
  const uint64_t span_bytes = r.u64();
  if (span_bytes > r.left()) r.fail("spans past the end");
  spans = {r.take(size_t(span_bytes)), size_t(span_bytes)};
  cells = {data + r.offset(), r.left()};
  return res;
}

RankResult decode_result(const uint8_t* data, size_t size) {
  ByteView spans, cells;
  RankResult res = decode_result_in_place(data, size, spans, cells);
  res.spans.assign(spans.data, spans.data + spans.size);
  res.cells.assign(cells.data, cells.data + cells.size);
  return res;
}

void ResultLedger::accept(int source, const RankResult& res,
                          const std::vector<int>& devices_per_rank) {
  const std::string who = "rank " + std::to_string(source);
  if (source <= 0 || size_t(source) >= taken_.size() || size_t(source) >= devices_per_rank.size())
    throw std::runtime_error(who + ": a result from a rank that renders no sub-images");
  if (res.rank != source)
    throw std::runtime_error(who + " sent a result naming rank " + std::to_string(res.rank));
  if (res.frame != frame_)
    throw std::runtime_error(who + " sent frame " + std::to_string(res.frame) + " during frame " +
                             std::to_string(frame_));
  if (taken_[size_t(source)])
    throw std::runtime_error(who + " sent a second result for frame " + std::to_string(frame_));
  for (const auto& d : res.counters.devices)
    if (d.device < 0 || d.device >= devices_per_rank[size_t(source)])
      throw std::runtime_error(who + " reported device " + std::to_string(d.device) + " of " +
                               std::to_string(devices_per_rank[size_t(source)]));
  taken_[size_t(source)] = 1;
}

}  // namespace pray
