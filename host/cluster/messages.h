// host/cluster/messages.h — what the master and the leaders say to each other.
// Owns: the byte layout of a rank's frame plan (its tiles, which of its
// devices renders each, its sub-quadtree of Figure 4.9), of a rank's result
// (counters, per-device reports, throughput, the encoded sub-image).  Tiles
// and spans only: the MPI layer never sees tetrahedra (the broadcast mesh is
// mesh/mesh_codec.h's bytes).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "render/frame.h"
#include "tiling/quadtree.h"
#include "view/camera.h"

namespace pray {

struct RankPlan {
  int frame = 0;
  bool done = false;                           // no more frames: the leader leaves its loop
  Camera camera;                               // the frame's screen map (view/camera.h)
  std::vector<Tile> tiles;                     // this rank's tiles
  std::vector<std::vector<int>> device_tiles;  // per local device, indices into tiles
  SubQuadtree quadtree;                        // leaves' tile = index into tiles (may be empty)
  int cell_side = 1;                           // the estimate's cells (FramePlan::cells)
};

// A leader's frame, by phase (Table 5.12's split): waiting for its plan
// (from sending the previous result to this plan's arrival), rendering,
// encoding the sub-image, and sending the previous frame's result.
struct RankTimes {
  double wait_ms = 0;
  double render_ms = 0;
  double encode_ms = 0;
  double send_ms = 0;  // of the previous frame's result (this one is still being sent)
};

struct RankResult {
  int frame = 0;
  int rank = 0;
  FrameCounters counters;  // devices[] carry their rank
  RankTimes times;
  std::vector<uint8_t> spans;  // span_codec.h: the pixels
  std::vector<uint8_t> cells;  // span_codec.h: the cells of the next frame's estimate
};

std::vector<uint8_t> encode_plan(const RankPlan& plan);
RankPlan decode_plan(const uint8_t* data, size_t size);

std::vector<uint8_t> encode_result(const RankResult& result);
RankResult decode_result(const uint8_t* data, size_t size);
// The same without copying the pixels and cells: `spans` and `cells` point
// into [data, data + size), valid while it lives; the result's own vectors
// stay empty.
struct ByteView {
  const uint8_t* data = nullptr;
  size_t size = 0;
};
RankResult decode_result_in_place(const uint8_t* data, size_t size, ByteView& spans,
                                  ByteView& cells);

// The master's record of which ranks' results a frame has taken.  A result
// is taken from the rank MPI says sent it: it must name that rank (a result
// naming another would index another rank's devices), be for this frame,
// and come once (a second one, taken in place of a rank still rendering,
// left that rank's tiles black and ended with exit 0).  Device reports must
// name devices of the sender (`devices_per_rank`).
class ResultLedger {
 public:
  ResultLedger(int ranks, int frame) : taken_(size_t(ranks > 0 ? ranks : 0), 0), frame_(frame) {}
  // Throws std::runtime_error "rank R ..." when the result cannot be taken.
  void accept(int source, const RankResult& result, const std::vector<int>& devices_per_rank);

 private:
  std::vector<char> taken_;
  int frame_;
};

}  // namespace pray
