// host/render/opencl/cl_runtime.h — OpenCL plumbing for the opencl backend.
// Owns: platform/device discovery through the ICD loader, sub-devices
// (clCreateSubDevices, CL_DEVICE_PARTITION_EQUALLY) or extra queues, the one
// context, program builds from the embedded sources (kernels/*.cl), PoCL's
// kernel cache location, and error names ("clBuildProgram: CL_BUILD_PROGRAM_
// FAILURE (-11)").  Knows nothing of meshes or tiles.
#pragma once

#define CL_HPP_ENABLE_EXCEPTIONS
#define CL_HPP_TARGET_OPENCL_VERSION 120
#define CL_HPP_MINIMUM_OPENCL_VERSION 120
#include <CL/opencl.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace pray::cl_runtime {

// "CL_OUT_OF_RESOURCES (-5)".
std::string error_name(cl_int code);

// An OpenCL call failed: the message names the call and the error.
class Error : public std::runtime_error {
 public:
  Error(const std::string& call, cl_int code)
      : std::runtime_error("OpenCL " + call + " failed: " + error_name(code)), code_(code) {}
  cl_int code() const { return code_; }

 private:
  cl_int code_;
};

// Converts cl::Error into Error; call as `guard([&]{ ... })`.
template <class Fn>
auto guard(Fn&& fn) -> decltype(fn()) {
  try {
    return fn();
  } catch (const cl::Error& e) {
    throw Error(e.what(), e.err());
  }
}

struct Devices {
  cl::Platform platform;
  std::vector<cl::Device> devices;  // one entry per rendering device (may repeat a device)
  std::vector<std::string> names;
  cl::Context context;
  bool sub_devices = false;
};

// Points PoCL's kernel cache at a writable folder unless POCL_CACHE_DIR is
// already set, and removes the cache's damaged entries (util/kernel_cache.h)
// so that PoCL builds them again.  Once a process; must run before the
// first OpenCL call.
void ensure_kernel_cache_dir();

// Discovers the rendering devices.  `wanted` = 0: every device of the first
// platform that has any.  Otherwise that many: distinct devices first, then
// sub-devices of one device partitioned equally, else queues on one device.
// Returns an empty device list when there is no platform or device.
Devices discover(int wanted);

// Builds `source` for every device of the context; on failure throws Error
// with the first lines of the build log appended.
cl::Program build_program(const Devices& devices, const std::string& name,
                          const std::string& source, const std::string& options);

}  // namespace pray::cl_runtime
