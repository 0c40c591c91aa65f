cmake_minimum_required(VERSION 3.25)
project(pray VERSION 0.1.0 LANGUAGES C CXX)

# pray: hybrid CPU/OpenCL distributed volume renderer for tetrahedral meshes.
# Layout (docs/architecture.md): host/ (C++ modules, one noun each), kernels/ (OpenCL C,
# kernels/shared holds the math compiled by both), tests/, tools/.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PRAY_WERROR "Treat warnings as errors" ON)
# OFF: a binary for any x86-64 (the cpu backend's SIMD lanes still pick the
# best of SSE4, AVX2, AVX-512 at run time, through Highway's dispatch).
option(PRAY_NATIVE "Tune for the build machine (-march=native); OFF: portable" ON)
option(PRAY_WITH_OPENCL "Build the OpenCL backend" ON)
option(PRAY_WITH_MPI "Build the MPI cluster mode" ON)
option(PRAY_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(PRAY_TSAN "Build with ThreadSanitizer" OFF)
option(PRAY_FUZZ "Build libFuzzer targets (clang only)" OFF)
option(PRAY_BUILD_TESTS "Build the GoogleTest suite" ON)
# The Python package (python/): ON, OFF, or auto (built when pybind11 and a
# Python with its development files are found; -DPython_EXECUTABLE=... picks
# the Python).
set(PRAY_PYTHON auto CACHE STRING "Build the Python package (python/): auto, ON or OFF")
set_property(CACHE PRAY_PYTHON PROPERTY STRINGS auto ON OFF)

set(PRAY_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(PRAY_WERROR)
  list(APPEND PRAY_WARNINGS -Werror)
endif()

# The traversal's robustness rests on every +,-,* being rounded exactly as in
# the OpenCL kernels (which are built with FP_CONTRACT OFF): never let the
# compiler fuse a*b+c behind our back, never assume no signed zeros.
add_compile_options(-ffp-contract=off -fno-fast-math)
if(PRAY_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native PRAY_HAS_MARCH_NATIVE)
  if(PRAY_HAS_MARCH_NATIVE)
    add_compile_options(-march=native)
  endif()
endif()
if(PRAY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(PRAY_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(Threads REQUIRED)
find_package(glm REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(PNG REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(EXPAT REQUIRED)  # VTK XML files (.vtu, .pvtu, .pvd)
find_package(ZLIB REQUIRED)   # their vtkZLibDataCompressor blocks
# Highway (libhwy-dev): the cpu backend's SIMD lanes, dispatched at run time
# (host/render/cpu/ray_lanes.h); without it the cpu backend walks one ray at
# a time.
find_package(hwy CONFIG QUIET)
find_package(CLI11 QUIET CONFIG)
if(NOT CLI11_FOUND)
  find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
  add_library(CLI11::CLI11 INTERFACE IMPORTED)
  target_include_directories(CLI11::CLI11 INTERFACE ${CLI11_INCLUDE_DIR})
endif()

if(PRAY_WITH_OPENCL)
  find_package(OpenCL)
  if(NOT OpenCL_FOUND)
    message(WARNING "OpenCL not found: building without the opencl backend")
    set(PRAY_WITH_OPENCL OFF)
  endif()
endif()
if(PRAY_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(WARNING "MPI not found: building without cluster mode")
    set(PRAY_WITH_MPI OFF)
  endif()
endif()

set(PRAY_WITH_PYTHON OFF)
string(TOUPPER "${PRAY_PYTHON}" PRAY_PYTHON_CHOICE)
if(PRAY_PYTHON_CHOICE STREQUAL "AUTO" OR PRAY_PYTHON)
  set(PRAY_PYTHON_REQUIRED)
  if(NOT PRAY_PYTHON_CHOICE STREQUAL "AUTO")
    set(PRAY_PYTHON_REQUIRED REQUIRED)
  endif()
  find_package(Python 3.8 COMPONENTS Interpreter Development.Module ${PRAY_PYTHON_REQUIRED})
  if(Python_FOUND)
    find_package(pybind11 2.6 CONFIG ${PRAY_PYTHON_REQUIRED})
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    set(PRAY_WITH_PYTHON ON)
    # pray_core goes into the module, a shared object, as well as into the
    # CLI; no semantic interposition, so that GCC inlines and calls within
    # it as it does in an executable.
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    add_compile_options(-fno-semantic-interposition)
  else()
    message(STATUS "pray: no Python module (needs pybind11 and Python's development files: "
                   "Debian pybind11-dev python3-dev)")
  endif()
endif()

add_subdirectory(kernels)
add_subdirectory(host)

# cmake --install: the binary (its OpenCL kernels are compiled into it), the
# licence, the README and the user documentation.
include(GNUInstallDirs)
install(TARGETS pray RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES README.md LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
file(GLOB PRAY_USER_DOCS ${CMAKE_CURRENT_SOURCE_DIR}/docs/*.md)
install(FILES ${PRAY_USER_DOCS} DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
install(DIRECTORY docs/images DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)

if(PRAY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# fuzz/: libFuzzer targets (PRAY_FUZZ, clang), or the fuzz_smoke unit test
# that runs the same entry points in a normal test build.
if(PRAY_FUZZ)
  enable_testing()
endif()
if(PRAY_FUZZ OR PRAY_BUILD_TESTS)
  add_subdirectory(fuzz)
endif()
if(PRAY_WITH_PYTHON)
  add_subdirectory(python)
endif()
