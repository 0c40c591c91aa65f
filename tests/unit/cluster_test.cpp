// Cluster messages without MPI: span encoding (section 4.4), plans, results.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cluster/messages.h"
#include "cluster/span_codec.h"
#include "io/image.h"
#include "mesh/mesh_codec.h"
#include "mesh/scenes.h"
#include "plan/cell_frame.h"
#include "shared/types.h"
#include "tiling/regular.h"
#include "util/wire.h"

namespace pray {
namespace {

FrameBuffers random_frame(int w, int h, double density, std::mt19937& rng) {
  FrameBuffers f;
  f.resize(w, h);
  std::uniform_real_distribution<float> u(0, 1);
  for (size_t i = 0; i < f.steps.size(); ++i) {
    if (u(rng) >= density) continue;
    for (int c = 0; c < 4; ++c) f.image.rgba[4 * i + size_t(c)] = u(rng);
    f.steps[i] = uint32_t(rng() % 500);
    f.path[i] = u(rng) * 3;
    f.status[i] = uint8_t(1 + rng() % 15);
    f.entry[i] = int32_t(rng() % 100000);
    f.last_entry[i] = rng() % 2 ? f.entry[i] : int32_t(rng() % 100000);
    f.path_before_last[i] = f.last_entry[i] == f.entry[i] ? 0.0f : f.path[i] * u(rng);
  }
  return f;
}

// The spans carry the colours in the output's precision, nothing else: the
// master's frame starts zeroed, so an all-zero pixel is not sent.
TEST(SpanCodec, RoundTripIsLosslessOnSparseAndDenseRasters) {
  std::mt19937 rng(4);
  for (const double density : {0.0, 0.01, 0.3, 0.9, 1.0}) {
    for (const auto format : {PixelFormat::Float32, PixelFormat::Half, PixelFormat::Rgb8}) {
      const int w = 37, h = 29;
      const FrameBuffers src = random_frame(w, h, density, rng);
      const auto tiles = regular_tiles(w, h, 5);
      SpanCodecOptions o;
      o.format = format;
      o.background = {0.1f, 0.5f, 0.9f};
      std::vector<uint8_t> bytes;
      const size_t spans = encode_spans(src, tiles, o, bytes);
      // the busy pixels' colours, 8 bytes a span and the count
      size_t busy = 0;
      for (size_t i = 0; i < src.steps.size(); ++i) busy += src.image.rgba[4 * i] != 0;
      EXPECT_EQ(bytes.size(), busy * pixel_record_bytes(o) + 8 * spans + 4);
      FrameBuffers dst;
      dst.resize(w, h);
      decode_spans(bytes.data(), bytes.size(), o, dst);
      for (size_t i = 0; i < src.steps.size(); ++i) {
        const float* a = &src.image.rgba[4 * i];
        const float* b = &dst.image.rgba[4 * i];
        if (format == PixelFormat::Float32) {
          for (int c = 0; c < 4; ++c) ASSERT_EQ(a[c], b[c]);
        } else if (format == PixelFormat::Rgb8) {
          // lossless with respect to the 8-bit file: the same bytes
          uint8_t want[3], got[3];
          composite_rgb8(a, o.background, want);
          composite_rgb8(b, o.background, got);
          for (int c = 0; c < 3; ++c) ASSERT_EQ(want[c], got[c]);
        } else {
          for (int c = 0; c < 4; ++c) ASSERT_NEAR(a[c], b[c], 1e-3);
        }
      }
    }
  }
  EXPECT_EQ(pixel_record_bytes({PixelFormat::Rgb8}), 3u);
  EXPECT_EQ(pixel_record_bytes({PixelFormat::Half}), 8u);
  EXPECT_EQ(pixel_record_bytes({PixelFormat::Float32}), 16u);
}

// Random rays into cells, with or without the warp's inputs.
CellFrame random_cells(const CellGrid& grid, bool warp, double density, std::mt19937& rng) {
  Camera camera;
  camera.width = grid.width, camera.height = grid.height, camera.scale = 3;
  CellFrame cells;
  cells.reset(grid, camera, warp, false);
  std::uniform_real_distribution<float> u(0, 1);
  for (int row = 0; row < grid.height; ++row)
    for (int col = 0; col < grid.width; ++col) {
      if (u(rng) >= density) continue;
      PixelRay p;
      p.col = col, p.row = row;
      p.status = uint8_t(PRAY_RAY_ENTERED | (rng() % 3 == 0 ? PRAY_RAY_TERMINATED : 0));
      p.steps = uint32_t(rng() % 500);
      p.path = u(rng) * 3;
      p.entry_depth = u(rng) * 4 - 2;
      p.last_depth = rng() % 2 ? p.entry_depth - 1 : NAN;
      p.path_before_last = std::isnan(p.last_depth) ? 0.0f : p.path * u(rng);
      cells.add(p);
    }
  return cells;
}

// The cells of the next frame's estimate travel as their integer sums:
// decoded, they add up to the encoder's bitwise, whoever sent which part.
TEST(SpanCodec, CellsRoundTripAndAddUpWhateverTheSplit) {
  std::mt19937 rng(5);
  for (const bool warp : {false, true})
    for (const double density : {0.0, 0.05, 0.7}) {
      const CellGrid grid{45, 38, 4};
      const CellFrame src = random_cells(grid, warp, density, rng);
      std::vector<uint8_t> bytes;
      encode_cells(src, bytes);
      CellFrame dst;
      dst.reset(grid, src.camera(), warp, false);
      decode_cells(bytes.data(), bytes.size(), dst);
      EXPECT_EQ(dst.cells(), src.cells());
      // two halves, encoded apart and added: the whole
      CellFrame a = src, b = src;
      for (size_t i = 0; i < a.cells().size(); ++i) (i % 3 ? a : b).cells()[i] = CellRays{};
      std::vector<uint8_t> first, second;
      encode_cells(a, first);
      encode_cells(b, second);
      CellFrame sum;
      sum.reset(grid, src.camera(), warp, false);
      decode_cells(second.data(), second.size(), sum);
      decode_cells(first.data(), first.size(), sum);
      EXPECT_EQ(sum.cells(), src.cells());
      if (density == 0.0) {
        EXPECT_EQ(bytes.size(), 1u);  // no run
      }
    }
}

TEST(SpanCodec, MalformedCellsAreRefused) {
  std::mt19937 rng(6);
  const CellGrid grid{40, 40, 4};
  const CellFrame src = random_cells(grid, true, 0.5, rng);
  std::vector<uint8_t> bytes;
  encode_cells(src, bytes);
  for (size_t cut = 0; cut + 1 < bytes.size(); cut += 5) {
    CellFrame dst;
    dst.reset(grid, src.camera(), true, false);
    EXPECT_THROW(decode_cells(bytes.data(), cut, dst), std::runtime_error) << cut;
  }
  CellFrame smaller;  // runs past a smaller grid
  smaller.reset(CellGrid{20, 20, 4}, src.camera(), true, false);
  EXPECT_THROW(decode_cells(bytes.data(), bytes.size(), smaller), std::runtime_error);
  // one run of one cell whose only kind has no rays, then one with 17 rays in 16 pixels
  for (const std::vector<uint8_t>& bad :
       {std::vector<uint8_t>{1, 0, 1, 1, 0, 0}, std::vector<uint8_t>{1, 0, 1, 1, 17, 0}}) {
    CellFrame dst;
    dst.reset(grid, src.camera(), false, false);
    EXPECT_THROW(decode_cells(bad.data(), bad.size(), dst), std::runtime_error);
  }
}

TEST(SpanCodec, EmptyRasterIsJustTheCount) {
  FrameBuffers f;
  f.resize(16, 16);
  std::vector<uint8_t> bytes;
  EXPECT_EQ(encode_spans(f, regular_tiles(16, 16, 2), {}, bytes), 0u);
  EXPECT_EQ(bytes.size(), 4u);
}

TEST(SpanCodec, MalformedInputIsRefused) {
  std::mt19937 rng(8);
  const FrameBuffers src = random_frame(20, 20, 0.5, rng);
  std::vector<uint8_t> bytes;
  encode_spans(src, regular_tiles(20, 20, 2), {}, bytes);
  FrameBuffers dst;
  dst.resize(20, 20);
  for (size_t cut = 0; cut < bytes.size(); cut += 7)
    EXPECT_THROW(decode_spans(bytes.data(), cut, {}, dst), std::runtime_error) << cut;
  FrameBuffers small;
  small.resize(10, 10);  // offsets beyond the image
  EXPECT_THROW(decode_spans(bytes.data(), bytes.size(), {}, small), std::runtime_error);
  std::vector<uint8_t> huge = {0xff, 0xff, 0xff, 0xff};  // 4G spans claimed
  EXPECT_THROW(decode_spans(huge.data(), huge.size(), {}, dst), std::runtime_error);
}

// A span whose end is one pixel past the frame (offset + count = pixels + 1)
// would write past the raster: heap corruption from one bad message.  The
// last pixel is the frame's last; one more is refused, with or without the
// owner map.
TEST(SpanCodec, ASpanEndingPastTheFrameByOnePixelIsRefused) {
  const SpanCodecOptions o;
  ASSERT_EQ(pixel_record_bytes(o), 16u);
  const auto message = [&](uint32_t offset, uint32_t count) {
    std::vector<uint8_t> bytes;
    wire::Writer w(bytes);
    w.u32(1);  // one span
    w.u32(offset);
    w.u32(count);
    // each pixel's colour (float32 RGBA) red = 1
    for (uint32_t k = 0; k < count; ++k) {
      w.f32(1.0f);
      for (int c = 1; c < 4; ++c) w.f32(0.0f);
    }
    return bytes;
  };
  for (const bool owned : {false, true}) {
    SCOPED_TRACE(owned ? "with the owner map" : "without");
    const PixelOwners owner(6, 5, {Tile{0, 0, 6, 5}}, {1});
    const PixelOwners* map = owned ? &owner : nullptr;
    FrameBuffers dst;
    dst.resize(6, 5);  // 30 pixels
    const std::vector<uint8_t> last = message(25, 5), past = message(25, 6),
                               beyond = message(30, 1), whole = message(0, 30),
                               one_more = message(0, 31);
    EXPECT_EQ(decode_spans(last.data(), last.size(), o, dst, map, 1), 5u);
    EXPECT_EQ(dst.image.rgba[4 * 29], 1.0f);
    EXPECT_EQ(decode_spans(whole.data(), whole.size(), o, dst, map, 1), 30u);
    for (const auto* bad : {&past, &beyond, &one_more})
      EXPECT_THROW(decode_spans(bad->data(), bad->size(), o, dst, map, 1), std::runtime_error);
  }
}

// A sub-image writes its sender's tiles only: the master renders its own
// tiles into the same frame while it merges, so a span into another rank's
// pixels is refused, not written.
TEST(SpanCodec, ASpanOutsideTheSendersTilesIsRefused) {
  std::mt19937 rng(9);
  const FrameBuffers src = random_frame(20, 20, 1.0, rng);
  const auto tiles = regular_tiles(20, 20, 2);  // 4 tiles of 10x10
  std::vector<uint8_t> bytes;
  encode_spans(src, {tiles[1]}, {}, bytes);
  const PixelOwners owner(20, 20, tiles, {0, 3, 0, 0});
  FrameBuffers dst;
  dst.resize(20, 20);
  EXPECT_EQ(decode_spans(bytes.data(), bytes.size(), {}, dst, &owner, 3), 100u);
  // the tile's last pixel of its first row the master's
  Tile rest = tiles[1], corner = tiles[1], below = tiles[1];
  rest.y1 = rest.y0 + 1, rest.x1 -= 1;
  corner.y1 = corner.y0 + 1, corner.x0 = corner.x1 - 1;
  below.y0 += 1;
  const PixelOwners cut(20, 20, {tiles[0], rest, corner, below, tiles[2], tiles[3]},
                        {0, 3, 0, 3, 0, 0});
  FrameBuffers again;
  again.resize(20, 20);
  EXPECT_THROW(decode_spans(bytes.data(), bytes.size(), {}, again, &cut, 3), std::runtime_error);
  EXPECT_THROW(decode_spans(bytes.data(), bytes.size(), {}, again, &owner, 2), std::runtime_error);
  EXPECT_TRUE(std::all_of(again.image.rgba.begin(), again.image.rgba.end(),
                          [](float v) { return v == 0.0f; }));
}

// A sub-image of many pixels decodes in parts on several threads: the same
// pixels as one part would write, in every format; a message whose last span
// is malformed or outside the sender's tiles writes no pixel at all.
TEST(SpanCodec, ALargeSubImageDecodesInPartsAsOne) {
  std::mt19937 rng(12);
  const int w = 700, h = 600;  // 420 K pixels: several parts of 64 K
  const FrameBuffers src = random_frame(w, h, 0.8, rng);
  const auto tiles = regular_tiles(w, h, 7);
  std::vector<Tile> mine;
  for (size_t t = 0; t < tiles.size(); t += 2) mine.push_back(tiles[t]);
  std::vector<int32_t> rank_of_tile(tiles.size(), 0);
  for (size_t t = 0; t < tiles.size(); t += 2) rank_of_tile[t] = 1;
  const PixelOwners owner(w, h, tiles, rank_of_tile);
  for (const auto format : {PixelFormat::Float32, PixelFormat::Half, PixelFormat::Rgb8}) {
    SpanCodecOptions o;
    o.format = format;
    o.background = {0.2f, 0.3f, 0.4f};
    std::vector<uint8_t> bytes;
    encode_spans(src, mine, o, bytes);
    // one part: the spans one message at a time, each a sub-image of its own
    FrameBuffers want;
    want.resize(w, h);
    for (const Tile& t : mine) {
      std::vector<uint8_t> one;
      encode_spans(src, {t}, o, one);
      decode_spans(one.data(), one.size(), o, want);
    }
    FrameBuffers got;
    got.resize(w, h);
    const size_t written = decode_spans(bytes.data(), bytes.size(), o, got, &owner, 1);
    EXPECT_GT(written, size_t(2) << 16);  // two parts or more
    ASSERT_EQ(got.image.rgba, want.image.rgba);
    // the last span's pixel past the message, and a pixel of its tile
    // given to another rank: nothing written
    for (int bad = 0; bad < 2; ++bad) {
      std::vector<uint8_t> cut = bytes;
      std::vector<int32_t> ranks = rank_of_tile;
      if (bad == 0)
        cut.pop_back();
      else
        ranks[2 * (mine.size() - 1)] = 0;  // the last tile the master's
      const PixelOwners map(w, h, tiles, ranks);
      FrameBuffers none;
      none.resize(w, h);
      EXPECT_THROW(decode_spans(cut.data(), cut.size(), o, none, &map, 1), std::runtime_error);
      EXPECT_TRUE(std::all_of(none.image.rgba.begin(), none.image.rgba.end(),
                              [](float v) { return v == 0.0f; }));
    }
  }
}

// The owners of a frame's pixels as row runs answer what a map of a rank a
// pixel answers: every span of every length from every pixel, over tiles of
// three ranks (side by side, joined across tiles of one rank, a hole no tile
// covers and no rank owns), in one row and across rows.
TEST(SpanCodec, PixelOwnersAnswerAsAPixelMap) {
  const int w = 13, h = 9;
  const std::vector<Tile> tiles = {{0, 0, 5, 4},  {5, 0, 9, 4}, {9, 0, 13, 4},
                                   {0, 4, 13, 6}, {0, 6, 4, 9}, {6, 6, 13, 9}};
  const std::vector<int32_t> rank = {1, 1, 2, 0, 2, 1};
  std::vector<int32_t> map(size_t(w) * h, -1);
  for (size_t t = 0; t < tiles.size(); ++t)
    for (int y = tiles[t].y0; y < tiles[t].y1; ++y)
      for (int x = tiles[t].x0; x < tiles[t].x1; ++x) map[size_t(y) * w + size_t(x)] = rank[t];
  const PixelOwners owners(w, h, tiles, rank);
  for (int32_t r = -1; r <= 2; ++r)
    for (uint64_t offset = 0; offset <= map.size(); ++offset)
      for (uint64_t count = 1; offset + count <= map.size() + 1; ++count) {
        const bool want =
            r >= 0 && offset + count <= map.size() &&
            std::all_of(map.begin() + ptrdiff_t(offset), map.begin() + ptrdiff_t(offset + count),
                        [&](int32_t o) { return o == r; });
        ASSERT_EQ(owners.owns(r, offset, count), want) << r << " " << offset << " " << count;
      }
}

// A rank clears what it renders, encodes and sums: its tiles in every
// buffer, and the master the whole image (the leaders send busy pixels
// only); the rest keeps its values.  A new size clears everything.
TEST(FrameBuffers, ResetClearsTheTilesAndTheWholeImageWhenAsked) {
  std::mt19937 rng(21);
  const int w = 90, h = 70;
  const auto tiles = regular_tiles(w, h, 5);
  const std::vector<Tile> mine = {tiles[0], tiles[7], tiles[24]};
  std::vector<char> in_mine(size_t(w) * h, 0);
  for (const Tile& t : mine)
    for (int y = t.y0; y < t.y1; ++y)
      for (int x = t.x0; x < t.x1; ++x) in_mine[size_t(y) * w + size_t(x)] = 1;
  for (const bool whole : {false, true})
    for (const int threads : {1, 3}) {
      const FrameBuffers dirty = random_frame(w, h, 1.0, rng);
      FrameBuffers b = dirty;
      b.reset(w, h, mine, whole, threads);
      FrameBuffers clear;
      clear.resize(w, h);
      for (size_t i = 0; i < in_mine.size(); ++i) {
        const FrameBuffers& want = in_mine[i] ? clear : dirty;
        ASSERT_EQ(b.steps[i], want.steps[i]) << i;
        ASSERT_EQ(b.path[i], want.path[i]) << i;
        ASSERT_EQ(b.status[i], want.status[i]) << i;
        ASSERT_EQ(b.entry[i], want.entry[i]) << i;
        ASSERT_EQ(b.last_entry[i], want.last_entry[i]) << i;
        ASSERT_EQ(b.path_before_last[i], want.path_before_last[i]) << i;
        const FrameBuffers& colour = in_mine[i] || whole ? clear : dirty;
        for (int c = 0; c < 4; ++c)
          ASSERT_EQ(b.image.rgba[4 * i + size_t(c)], colour.image.rgba[4 * i + size_t(c)]);
      }
      FrameBuffers other = dirty;
      other.reset(w + 1, h, mine, false, threads);
      FrameBuffers bigger;
      bigger.resize(w + 1, h);
      EXPECT_EQ(other.image.rgba, bigger.image.rgba);
      EXPECT_EQ(other.steps, bigger.steps);
      EXPECT_EQ(other.entry, bigger.entry);
    }
}

TEST(Messages, PlanResultAndMeshRoundTrip) {
  RankPlan p;
  p.frame = 7;
  p.camera.angles = {1, 2, 3};
  // every field of the camera travels (a perspective one: the leaders render it as it is)
  p.camera.rotation = glm::dmat3(0, 0, 1, 1, 0, 0, 0, 1, 0);
  p.camera.center = {4, 5, 6};
  p.camera.scale = 7, p.camera.origin_x = 8, p.camera.origin_y = 9;
  p.camera.width = 16, p.camera.height = 8;
  p.camera.perspective = true, p.camera.depth_scale = 10;
  p.tiles = {{0, 0, 8, 8}, {8, 0, 16, 8}};
  p.device_tiles = {{1}, {0}, {}};
  p.quadtree.nodes.resize(3);
  p.quadtree.nodes[0].rect = {0, 0, 16, 8};
  p.quadtree.nodes[0].child[0] = 1;
  p.quadtree.nodes[0].child[1] = 2;
  p.quadtree.nodes[1].tile = 0;
  p.quadtree.nodes[2].tile = 1;
  const auto bytes = encode_plan(p);
  const RankPlan q = decode_plan(bytes.data(), bytes.size());
  EXPECT_EQ(q.frame, 7);
  EXPECT_EQ(q.camera.angles.rz, 3);
  EXPECT_EQ(q.camera.rotation, p.camera.rotation);
  EXPECT_EQ(q.camera.center, p.camera.center);
  EXPECT_EQ(q.camera.scale, 7);
  EXPECT_EQ(q.camera.origin_x, 8);
  EXPECT_EQ(q.camera.origin_y, 9);
  EXPECT_EQ(q.camera.width, 16);
  EXPECT_EQ(q.camera.height, 8);
  EXPECT_TRUE(q.camera.perspective);
  EXPECT_EQ(q.camera.depth_scale, 10);
  EXPECT_EQ(q.device_tiles, p.device_tiles);
  EXPECT_EQ(q.tiles[1].x1, 16);
  EXPECT_EQ(q.quadtree.nodes[0].child[1], 2);
  EXPECT_EQ(q.quadtree.nodes[2].tile, 1);
  for (size_t cut = 0; cut < bytes.size(); ++cut)
    EXPECT_THROW(decode_plan(bytes.data(), cut), std::runtime_error);

  RankResult r;
  r.frame = 3;
  r.rank = 2;
  r.counters.rays = 11;
  r.counters.lost_rays = 1;
  r.counters.devices.push_back({2, 1, 5, 6.5, 1.5, 9.25, 123});
  r.times = {1.5, 2.25, 3.0, 4.75};
  r.spans = {1, 2, 3};
  r.cells = {4, 5};
  const auto rb = encode_result(r);
  const RankResult s = decode_result(rb.data(), rb.size());
  EXPECT_EQ(s.rank, 2);
  EXPECT_EQ(s.counters.rays, 11);
  EXPECT_EQ(s.counters.devices[0].steps, 123);
  EXPECT_EQ(s.counters.devices[0].render_ms, 9.25);
  EXPECT_EQ(s.times.wait_ms, 1.5);
  EXPECT_EQ(s.times.render_ms, 2.25);
  EXPECT_EQ(s.times.encode_ms, 3.0);
  EXPECT_EQ(s.times.send_ms, 4.75);
  EXPECT_EQ(s.spans, r.spans);
  EXPECT_EQ(s.cells, r.cells);

  const TetMesh mesh = build_mesh(make_scene("shell:8"));
  const auto mb = encode_mesh(mesh);
  const TetMesh back = decode_mesh(mb.data(), mb.size());
  EXPECT_EQ(back.tets.size(), mesh.tets.size());
  EXPECT_EQ(back.external_faces, mesh.external_faces);
  EXPECT_EQ(back.radius, mesh.radius);
  EXPECT_EQ(back.vertices.back().s, mesh.vertices.back().s);
  EXPECT_NE(back.id, mesh.id);
  EXPECT_THROW(decode_mesh(mb.data(), mb.size() / 2), std::runtime_error);
  // a boundary face naming a tet that does not exist (found by fuzz_messages)
  TetMesh bad = mesh;
  bad.external_faces[0] = int32_t(mesh.tets.size() << 2);
  const auto bb = encode_mesh(bad);
  EXPECT_THROW(decode_mesh(bb.data(), bb.size()), std::runtime_error);
  // a quadtree child below -1
  RankPlan bp = p;
  bp.quadtree.nodes[0].child[2] = -7;
  const auto pb = encode_plan(bp);
  EXPECT_THROW(decode_plan(pb.data(), pb.size()), std::runtime_error);
}

// A rank's plan is input: a quadtree node that is its own child (or an
// ancestor's, or two parents' child) made restrict_quadtree append forever
// and the faces-per-quadtree walk loop.  Children come after their parent,
// each once.
TEST(Messages, APlanQuadtreeMustBeATreeNumberedParentsFirst) {
  RankPlan p;
  p.tiles = {{0, 0, 8, 8}, {8, 0, 16, 8}};
  p.device_tiles = {{0, 1}};
  p.quadtree.nodes.resize(3);
  p.quadtree.nodes[0].rect = {0, 0, 16, 8};
  p.quadtree.nodes[0].child[0] = 1;
  p.quadtree.nodes[0].child[1] = 2;
  p.quadtree.nodes[1].tile = 0;
  p.quadtree.nodes[2].tile = 1;
  const auto good = encode_plan(p);
  EXPECT_NO_THROW(decode_plan(good.data(), good.size()));
  const auto refused = [&](int node, int slot, int child, const char* why) {
    RankPlan bad = p;
    bad.quadtree.nodes[size_t(node)].child[slot] = child;
    const auto bytes = encode_plan(bad);
    try {
      decode_plan(bytes.data(), bytes.size());
      ADD_FAILURE() << "accepted child " << child << " of node " << node;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  refused(0, 2, 0, "quadtree child not after its parent");  // its own child
  refused(2, 0, 0, "quadtree child not after its parent");  // a cycle through the root
  refused(1, 0, 2, "quadtree node with two parents");       // a DAG
}

// The master takes a result from the rank MPI names as its sender: a result
// claiming another rank, a second one from a rank (which left another
// rank's tiles black with exit 0), one for another frame or naming a device
// the rank does not have is an error naming the sender.
TEST(Messages, TheMasterTakesEachRanksResultOncePerFrame) {
  const std::vector<int> devices = {2, 1, 3};
  RankResult r;
  r.frame = 4;
  r.rank = 1;
  r.counters.devices.push_back({1, 0, 1, 0, 0, 0, 0});
  ResultLedger ledger(3, 4);
  const auto error = [&](int source, const RankResult& res) -> std::string {
    try {
      ledger.accept(source, res, devices);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(error(1, r), "");
  EXPECT_EQ(error(1, r), "rank 1 sent a second result for frame 4");
  RankResult lying = r;  // rank 2 claims to be rank 1
  EXPECT_EQ(error(2, lying), "rank 2 sent a result naming rank 1");
  RankResult late = r;
  late.rank = 2, late.frame = 3;
  EXPECT_EQ(error(2, late), "rank 2 sent frame 3 during frame 4");
  RankResult device = r;
  device.rank = 2;
  device.counters.devices[0].device = 3;
  EXPECT_EQ(error(2, device), "rank 2 reported device 3 of 3");
  EXPECT_NE(error(0, r), "");
  EXPECT_NE(error(5, r), "");
  device.counters.devices[0].device = 2;
  EXPECT_EQ(error(2, device), "");
}

// Every count of FrameCounters crosses the wire, the integration's piece
// counts included: stats.json's counts cover every rank, not rank 0's.
TEST(Messages, AResultCarriesEveryCounter) {
  RankResult r;
  r.frame = 1;
  r.rank = 1;
  FrameCounters& c = r.counters;
  c.rays = 1, c.steps = 2, c.lost_rays = 3, c.degenerate_rays = 4, c.terminated_rays = 5;
  c.cheap_pieces = 6, c.exact_pieces = 7, c.entries = 8, c.split_regions = 9;
  c.error_bound = 2.5e-4;
  const auto bytes = encode_result(r);
  const FrameCounters back = decode_result(bytes.data(), bytes.size()).counters;
  FrameCounters sum;
  sum.add(back);
  sum.add(c);
  for (const auto& [got, want] : std::vector<std::pair<int64_t, int64_t>>{{sum.rays, 2},
                                                                          {sum.steps, 4},
                                                                          {sum.lost_rays, 6},
                                                                          {sum.degenerate_rays, 8},
                                                                          {sum.terminated_rays, 10},
                                                                          {sum.cheap_pieces, 12},
                                                                          {sum.exact_pieces, 14},
                                                                          {sum.entries, 16},
                                                                          {sum.split_regions, 18}})
    EXPECT_EQ(got, want);
  EXPECT_EQ(sum.error_bound, 2.5e-4);  // the largest pixel bound: a max, not a sum
  // FrameCounters::add covers every count: a field added to the struct and
  // not to add() (or to the wire) changes its size and fails here.
  static_assert(sizeof(FrameCounters) == 9 * 8 + 4 * 8 + sizeof(std::vector<DeviceReport>),
                "a new FrameCounters field: add it to add(), put_counters and this test");
}

}  // namespace
}  // namespace pray
