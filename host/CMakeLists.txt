# pray_core: every host module (one folder per noun, docs/architecture.md); the pray
# binary is host/app/main.cpp on top of it.
file(GLOB_RECURSE PRAY_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER PRAY_CORE_SOURCES EXCLUDE REGEX "/app/main\\.cpp$")
if(NOT PRAY_WITH_OPENCL)
  list(FILTER PRAY_CORE_SOURCES EXCLUDE REGEX "/render/opencl/")
endif()
if(NOT PRAY_WITH_MPI)
  list(FILTER PRAY_CORE_SOURCES EXCLUDE REGEX "/cluster/mpi_")
endif()

add_library(pray_core STATIC ${PRAY_CORE_SOURCES})
target_include_directories(pray_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/kernels)
target_compile_options(pray_core PRIVATE ${PRAY_WARNINGS})
target_compile_definitions(pray_core PUBLIC PRAY_VERSION="${PROJECT_VERSION}")
target_link_libraries(pray_core PUBLIC Threads::Threads glm::glm OpenEXR::OpenEXR PNG::PNG
                      nlohmann_json::nlohmann_json CLI11::CLI11 EXPAT::EXPAT ZLIB::ZLIB
                      pray_kernel_sources)
if(PRAY_WITH_OPENCL)
  target_compile_definitions(pray_core PUBLIC PRAY_WITH_OPENCL=1 CL_TARGET_OPENCL_VERSION=120)
  target_link_libraries(pray_core PUBLIC OpenCL::OpenCL)
endif()
if(hwy_FOUND)
  # HWY_WANT_AVX3_DL: Highway 1.0.3 leaves AVX3_DL out of its dispatch targets
  # unless asked, and then fails to compile (#error "best baseline should be
  # included in dynamic targets") when -march=native makes AVX3_DL the static
  # target, as on AMD Zen 4/5 and Intel Ice Lake or later.
  target_compile_definitions(pray_core PRIVATE PRAY_WITH_HWY=1 PUBLIC HWY_WANT_AVX3_DL=1)
  target_link_libraries(pray_core PUBLIC hwy::hwy)
endif()
if(PRAY_WITH_MPI)
  target_compile_definitions(pray_core PUBLIC PRAY_WITH_MPI=1)
  target_link_libraries(pray_core PUBLIC MPI::MPI_CXX)
endif()

add_executable(pray app/main.cpp)
target_compile_options(pray PRIVATE ${PRAY_WARNINGS})
target_link_libraries(pray PRIVATE pray_core)
set_target_properties(pray PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
