// host/render/single_frame.h — one frame, end to end, with regular tiles:
// the short path used by tests, benchmarks and tools that do not need the
// adaptive decomposition or the cluster.  Owns nothing but the glue.
#pragma once

#include <string>

#include "render/backend.h"
#include "render/frame_context.h"

namespace pray {

struct FrameSpec : FrameSettings {
  ViewAngles angles;
  // An explicit camera (host/view/camera.h) instead of the fit at `angles`;
  // its width and height are replaced by the spec's.
  bool has_camera = false;
  ViewCamera camera;
  int width = 256, height = 256;
  int tiles = 8;  // regular n x n
  std::string tf = "rainbow";
};

struct FrameResult {
  FrameBuffers buffers;
  FrameCounters counters;
};

FrameResult render_frame(Backend& backend, const TetMesh& mesh, const FrameSpec& spec);

}  // namespace pray
