// host/render/backend.h — the interface every renderer implements.
// Owns: nothing but the contract.  A backend renders the tiles it is given,
// device by device (device_tiles[d] lists indices into `tiles`), into the
// frame buffers, and reports counters.  It never decides tiling or
// assignment (host/tiling, host/schedule do).
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/frame.h"

namespace pray {

class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string name() const = 0;
  virtual int device_count() const = 0;
  virtual std::string device_name(int device) const = 0;
  virtual void render(const FrameContext& ctx, const std::vector<Tile>& tiles,
                      const std::vector<std::vector<int>>& device_tiles, FrameBuffers& out,
                      FrameCounters& counters) = 0;
};

// The backend cannot run here (no OpenCL platform or device, or its kernels
// failed to build).  The app falls back to the cpu backend with one warning,
// unless the user asked for this backend explicitly.
class BackendUnavailable : public std::runtime_error {
 public:
  enum class Reason { NoPlatform, BuildFailed };
  BackendUnavailable(Reason reason, const std::string& what)
      : std::runtime_error(what), reason_(reason) {}
  Reason reason() const { return reason_; }

 private:
  Reason reason_;
};

std::unique_ptr<Backend> make_cpu_backend(int threads);
// lanes: walk rays in SIMD lanes where this CPU and the frame allow
// (host/render/cpu/ray_lanes.h; the default, bitwise the same images); false:
// one ray at a time always (the tests compare the two).
std::unique_ptr<Backend> make_cpu_backend(int threads, bool lanes);
std::unique_ptr<Backend> make_reference_backend(int threads);

struct OpenClOptions {
  int devices = 0;  // rendering devices: 0 = every OpenCL device found
  Precision precision = Precision::Float;
  std::string extra_build_options;  // appended to the kernel build options
  // Several rays per work-item in vector lanes where that kernel covers the
  // frame (float, watertight, constant or auto); false: one ray per
  // work-item always (the tests compare the two).
  bool vector_lanes = true;
  // The lanes' vector width (kernels/shared/vector.h: 4, 8 or 16 floats); 0:
  // the devices' native float vector width, or PRAY_OPENCL_LANE_WIDTH from
  // the environment (another CPU kind's width, timed on this one).
  int lane_width = 0;
};
// Throws BackendUnavailable when this build or machine has no usable OpenCL.
std::unique_ptr<Backend> make_opencl_backend(const OpenClOptions& options);
// The first OpenCL platform's name and version ("PoCL: OpenCL 3.0 PoCL 3.1 ..."),
// or "no OpenCL" (a build without it, or no platform).
std::string opencl_platform_version();

}  // namespace pray
