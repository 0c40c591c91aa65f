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
  bool done = false;  // no more frames: the leader leaves its loop
  ViewAngles angles;
  std::vector<Tile> tiles;                     // this rank's tiles
  std::vector<std::vector<int>> device_tiles;  // per local device, indices into tiles
  SubQuadtree quadtree;                        // leaves' tile = index into tiles (may be empty)
};

struct RankResult {
  int frame = 0;
  int rank = 0;
  FrameCounters counters;       // devices[] carry their rank
  std::vector<double> weights;  // measured relative throughput per local device
  double encode_ms = 0;
  std::vector<uint8_t> spans;  // span_codec.h
};

std::vector<uint8_t> encode_plan(const RankPlan& plan);
RankPlan decode_plan(const uint8_t* data, size_t size);

std::vector<uint8_t> encode_result(const RankResult& result);
RankResult decode_result(const uint8_t* data, size_t size);

}  // namespace pray
