// host/render/backend_fallback.cpp — make_opencl_backend for builds without
// OpenCL (PRAY_WITH_OPENCL=OFF): the app then falls back to the cpu backend.
#include "render/backend.h"

#ifndef PRAY_WITH_OPENCL
namespace pray {
std::unique_ptr<Backend> make_opencl_backend(const OpenClOptions&) {
  throw BackendUnavailable(BackendUnavailable::Reason::NoPlatform,
                           "this pray was built without OpenCL");
}
std::string opencl_platform_version() {
  return "no OpenCL";
}
}  // namespace pray
#endif
