#include "render/opencl/cl_runtime.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <system_error>

#include "util/kernel_cache.h"
#include "util/log.h"
#include "util/private_dir.h"

namespace pray::cl_runtime {

std::string error_name(cl_int code) {
  const char* name = "unknown error";
  switch (code) {
#define PRAY_CL_ERROR(e) \
  case e:                \
    name = #e;           \
    break;
    PRAY_CL_ERROR(CL_SUCCESS)
    PRAY_CL_ERROR(CL_DEVICE_NOT_FOUND)
    PRAY_CL_ERROR(CL_DEVICE_NOT_AVAILABLE)
    PRAY_CL_ERROR(CL_COMPILER_NOT_AVAILABLE)
    PRAY_CL_ERROR(CL_MEM_OBJECT_ALLOCATION_FAILURE)
    PRAY_CL_ERROR(CL_OUT_OF_RESOURCES)
    PRAY_CL_ERROR(CL_OUT_OF_HOST_MEMORY)
    PRAY_CL_ERROR(CL_PROFILING_INFO_NOT_AVAILABLE)
    PRAY_CL_ERROR(CL_MEM_COPY_OVERLAP)
    PRAY_CL_ERROR(CL_IMAGE_FORMAT_MISMATCH)
    PRAY_CL_ERROR(CL_IMAGE_FORMAT_NOT_SUPPORTED)
    PRAY_CL_ERROR(CL_BUILD_PROGRAM_FAILURE)
    PRAY_CL_ERROR(CL_MAP_FAILURE)
    PRAY_CL_ERROR(CL_MISALIGNED_SUB_BUFFER_OFFSET)
    PRAY_CL_ERROR(CL_EXEC_STATUS_ERROR_FOR_EVENTS_IN_WAIT_LIST)
    PRAY_CL_ERROR(CL_COMPILE_PROGRAM_FAILURE)
    PRAY_CL_ERROR(CL_LINKER_NOT_AVAILABLE)
    PRAY_CL_ERROR(CL_LINK_PROGRAM_FAILURE)
    PRAY_CL_ERROR(CL_DEVICE_PARTITION_FAILED)
    PRAY_CL_ERROR(CL_KERNEL_ARG_INFO_NOT_AVAILABLE)
    PRAY_CL_ERROR(CL_INVALID_VALUE)
    PRAY_CL_ERROR(CL_INVALID_DEVICE_TYPE)
    PRAY_CL_ERROR(CL_INVALID_PLATFORM)
    PRAY_CL_ERROR(CL_INVALID_DEVICE)
    PRAY_CL_ERROR(CL_INVALID_CONTEXT)
    PRAY_CL_ERROR(CL_INVALID_QUEUE_PROPERTIES)
    PRAY_CL_ERROR(CL_INVALID_COMMAND_QUEUE)
    PRAY_CL_ERROR(CL_INVALID_HOST_PTR)
    PRAY_CL_ERROR(CL_INVALID_MEM_OBJECT)
    PRAY_CL_ERROR(CL_INVALID_IMAGE_FORMAT_DESCRIPTOR)
    PRAY_CL_ERROR(CL_INVALID_IMAGE_SIZE)
    PRAY_CL_ERROR(CL_INVALID_SAMPLER)
    PRAY_CL_ERROR(CL_INVALID_BINARY)
    PRAY_CL_ERROR(CL_INVALID_BUILD_OPTIONS)
    PRAY_CL_ERROR(CL_INVALID_PROGRAM)
    PRAY_CL_ERROR(CL_INVALID_PROGRAM_EXECUTABLE)
    PRAY_CL_ERROR(CL_INVALID_KERNEL_NAME)
    PRAY_CL_ERROR(CL_INVALID_KERNEL_DEFINITION)
    PRAY_CL_ERROR(CL_INVALID_KERNEL)
    PRAY_CL_ERROR(CL_INVALID_ARG_INDEX)
    PRAY_CL_ERROR(CL_INVALID_ARG_VALUE)
    PRAY_CL_ERROR(CL_INVALID_ARG_SIZE)
    PRAY_CL_ERROR(CL_INVALID_KERNEL_ARGS)
    PRAY_CL_ERROR(CL_INVALID_WORK_DIMENSION)
    PRAY_CL_ERROR(CL_INVALID_WORK_GROUP_SIZE)
    PRAY_CL_ERROR(CL_INVALID_WORK_ITEM_SIZE)
    PRAY_CL_ERROR(CL_INVALID_GLOBAL_OFFSET)
    PRAY_CL_ERROR(CL_INVALID_EVENT_WAIT_LIST)
    PRAY_CL_ERROR(CL_INVALID_EVENT)
    PRAY_CL_ERROR(CL_INVALID_OPERATION)
    PRAY_CL_ERROR(CL_INVALID_GL_OBJECT)
    PRAY_CL_ERROR(CL_INVALID_BUFFER_SIZE)
    PRAY_CL_ERROR(CL_INVALID_MIP_LEVEL)
    PRAY_CL_ERROR(CL_INVALID_GLOBAL_WORK_SIZE)
    PRAY_CL_ERROR(CL_INVALID_PROPERTY)
    PRAY_CL_ERROR(CL_INVALID_IMAGE_DESCRIPTOR)
    PRAY_CL_ERROR(CL_INVALID_COMPILER_OPTIONS)
    PRAY_CL_ERROR(CL_INVALID_LINKER_OPTIONS)
    PRAY_CL_ERROR(CL_INVALID_DEVICE_PARTITION_COUNT)
#undef PRAY_CL_ERROR
    case -1001:
      name = "CL_PLATFORM_NOT_FOUND_KHR";
      break;
    default:
      break;
  }
  return std::string(name) + " (" + std::to_string(code) + ")";
}

namespace {

// A damaged entry aborts PoCL (SIGABRT) on every run that builds its
// program: removed before PoCL starts, it is built again.
void remove_damaged_entries(const std::string& cache) {
  const std::vector<std::string> removed = remove_damaged_kernel_cache_entries(cache);
  if (removed.empty()) return;
  log_warning("kernel cache: " + std::to_string(removed.size()) + " damaged entr" +
              (removed.size() == 1 ? "y" : "ies") + " removed, built again (" + removed.front() +
              (removed.size() > 1 ? "; ..." : "") + ")");
}

void choose_kernel_cache_dir() {
  if (const char* given = std::getenv("POCL_CACHE_DIR")) {
    const char* caching = std::getenv("POCL_KERNEL_CACHE");
    if (!caching || std::string(caching) != "0") remove_damaged_entries(given);
    return;
  }
  namespace fs = std::filesystem;
  std::vector<std::string> candidates;
  if (const char* x = std::getenv("XDG_CACHE_HOME"))
    candidates.push_back(std::string(x) + "/pray/pocl");
  if (const char* h = std::getenv("HOME"))
    candidates.push_back(std::string(h) + "/.cache/pray/pocl");
  std::error_code ec;
  const fs::path temp = fs::temp_directory_path(ec);
  const std::string temp_dir = ec ? "/tmp" : temp.string();
  candidates.push_back(temp_dir + "/pray-pocl-" + std::to_string(::getuid()));
  // PoCL runs the binaries it finds there: a folder another user created
  // first (or a symlink planted in /tmp) is refused, and with no private
  // folder PoCL builds into a fresh one (nothing cached) rather than into
  // its own default, which is /tmp/POCL_CACHE without a HOME.
  std::vector<std::string> refused;
  const std::string dir = choose_private_dir(candidates, temp_dir, &refused);
  for (const auto& why : refused)
    if (why.rfind(temp_dir + "/", 0) == 0)  // /tmp is shared; the user's own folders are not news
      log_warning("kernel cache " + why + "; not used");
  if (!dir.empty()) {
    remove_damaged_entries(dir);
    ::setenv("POCL_CACHE_DIR", dir.c_str(), 0);
  } else {
    ::setenv("POCL_KERNEL_CACHE", "0", 0);  // no private folder at all: at least do not reuse
  }
}

}  // namespace

void ensure_kernel_cache_dir() {
  static std::once_flag once;
  std::call_once(once, choose_kernel_cache_dir);
}

Devices discover(int wanted) {
  Devices out;
  std::vector<cl::Platform> platforms;
  try {
    cl::Platform::get(&platforms);
  } catch (const cl::Error&) {
    return out;  // no ICD / no platform
  }
  std::vector<cl::Device> roots;
  for (const auto& p : platforms) {
    try {
      p.getDevices(CL_DEVICE_TYPE_ALL, &roots);
    } catch (const cl::Error&) {
      roots.clear();
    }
    if (!roots.empty()) {
      out.platform = p;
      break;
    }
  }
  if (roots.empty()) return out;

  auto name_of = [](const cl::Device& d) { return d.getInfo<CL_DEVICE_NAME>(); };
  if (wanted <= 0 || size_t(wanted) <= roots.size()) {
    const size_t n = wanted <= 0 ? roots.size() : size_t(wanted);
    for (size_t i = 0; i < n; ++i) {
      out.devices.push_back(roots[i]);
      out.names.push_back(name_of(roots[i]));
    }
  } else {
    // More rendering devices than OpenCL devices: split the first one.
    cl::Device root = roots[0];
    const cl_uint units = root.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
    const cl_uint per = units / cl_uint(wanted);
    std::vector<cl::Device> subs;
    if (per >= 1) {
      const cl_device_partition_property props[] = {CL_DEVICE_PARTITION_EQUALLY,
                                                    cl_device_partition_property(per), 0};
      try {
        root.createSubDevices(props, &subs);
      } catch (const cl::Error&) {
        subs.clear();
      }
    }
    if (subs.size() >= size_t(wanted)) {
      out.sub_devices = true;
      for (int i = 0; i < wanted; ++i) {
        out.devices.push_back(subs[size_t(i)]);
        out.names.push_back(name_of(root) + " [sub-device " + std::to_string(i) + ", " +
                            std::to_string(per) + " CU]");
      }
    } else {
      for (int i = 0; i < wanted; ++i) {
        out.devices.push_back(root);
        out.names.push_back(name_of(root) + " [queue " + std::to_string(i) + "]");
      }
    }
  }
  // One context over the distinct devices.
  std::vector<cl::Device> distinct;
  for (const auto& d : out.devices) {
    bool seen = false;
    for (const auto& e : distinct) seen = seen || e() == d();
    if (!seen) distinct.push_back(d);
  }
  out.context = guard([&] { return cl::Context(distinct); });
  return out;
}

cl::Program build_program(const Devices& devices, const std::string& name,
                          const std::string& source, const std::string& options) {
  cl::Program program = guard([&] { return cl::Program(devices.context, source); });
  try {
    program.build(options.c_str());
  } catch (const cl::Error& e) {
    std::string log;
    try {
      for (const auto& entry : program.getBuildInfo<CL_PROGRAM_BUILD_LOG>()) log += entry.second;
    } catch (const cl::Error&) {
    }
    // First error line of the log, enough to act on.
    std::istringstream lines(log);
    std::string line, first;
    while (std::getline(lines, line))
      if (line.find("error") != std::string::npos) {
        first = line;
        break;
      }
    throw Error(
        std::string(e.what()) + " (" + name + ".cl" + (first.empty() ? "" : ": " + first) + ")",
        e.err());
  }
  return program;
}

}  // namespace pray::cl_runtime
