// host/render/single_frame.h — one frame, end to end, with regular tiles:
// the short path used by tests, benchmarks and tools that do not need the
// adaptive decomposition or the cluster.  Owns nothing but the glue.
#pragma once

#include <string>

#include "optics/transfer_function.h"
#include "render/backend.h"

namespace pray {

struct FrameSpec {
  ViewAngles angles;
  int width = 256, height = 256;
  int tiles = 8;  // regular n x n
  std::string tf = "rainbow";
  double density = 1.0;
  IntegratorConfig integrator;
  int traversal = PRAY_TRAVERSAL_WATERTIGHT;
  Precision precision = Precision::Float;
  ProjectionScheme projection = ProjectionScheme::Tiles;
  double cutoff = 1e-4;
};

struct FrameResult {
  FrameBuffers buffers;
  FrameCounters counters;
};

FrameResult render_frame(Backend& backend, const TetMesh& mesh, const FrameSpec& spec);

}  // namespace pray
