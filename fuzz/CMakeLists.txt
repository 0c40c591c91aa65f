# fuzz/ — fuzz targets for every parser of untrusted input and the cluster's
# message decoders (README.md).
# With PRAY_FUZZ (clang): one libFuzzer binary per target, build-*/fuzz/fuzz_<name>,
# and `ctest -L fuzz` runs each for 10 s from its seeds (tools/fuzz.sh runs longer).
# Otherwise, in a test build: fuzz_smoke (label unit), the same entries over the
# seed corpus and 20000 deterministic mutations per target, with any compiler.
set(PRAY_FUZZ_TARGETS off vtk vtu tetgen mesh tf image spans messages)

if(PRAY_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "PRAY_FUZZ needs clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all)
  # Only the parsers the targets reach, not the renderer: the fuzz build stays
  # small and does not break when the rest of host/ is mid-change.
  file(GLOB mesh_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/host/mesh/*.cpp)
  file(GLOB util_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/host/util/*.cpp)
  add_library(pray_fuzz_inputs STATIC
              ${mesh_sources} ${util_sources} ${PROJECT_SOURCE_DIR}/host/io/image.cpp
              ${PROJECT_SOURCE_DIR}/host/optics/transfer_function.cpp
              ${PROJECT_SOURCE_DIR}/host/cluster/span_codec.cpp
              ${PROJECT_SOURCE_DIR}/host/cluster/messages.cpp
              ${PROJECT_SOURCE_DIR}/host/tiling/quadtree.cpp
              ${PROJECT_SOURCE_DIR}/host/tiling/cost_map.cpp entries.cpp)
  target_include_directories(pray_fuzz_inputs PUBLIC ${PROJECT_SOURCE_DIR}/host
                             ${PROJECT_SOURCE_DIR}/kernels ${PROJECT_SOURCE_DIR})
  target_compile_options(pray_fuzz_inputs PRIVATE ${PRAY_WARNINGS}
                         PUBLIC -fsanitize=fuzzer-no-link ${sanitizers} -fno-omit-frame-pointer)
  target_link_options(pray_fuzz_inputs PUBLIC ${sanitizers})
  target_link_libraries(pray_fuzz_inputs PUBLIC Threads::Threads OpenEXR::OpenEXR PNG::PNG
                        EXPAT::EXPAT ZLIB::ZLIB)

  set(work ${PROJECT_BINARY_DIR}/fuzz/work)
  foreach(t ${PRAY_FUZZ_TARGETS})
    add_executable(fuzz_${t} fuzz_main.cpp)
    target_compile_definitions(fuzz_${t} PRIVATE PRAY_FUZZ_ENTRY=${t})
    target_compile_options(fuzz_${t} PRIVATE ${PRAY_WARNINGS})
    target_link_libraries(fuzz_${t} PRIVATE pray_fuzz_inputs)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
    list(APPEND all_fuzz fuzz_${t})
    # New inputs go to the first corpus folder (in the build tree), never to the seeds.
    file(MAKE_DIRECTORY ${work}/${t})
    add_test(NAME fuzz_${t}
             COMMAND fuzz_${t} -max_total_time=10 -rss_limit_mb=2048 -malloc_limit_mb=512 -timeout=10
                     -artifact_prefix=${work}/${t}- ${work}/${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
    set_tests_properties(fuzz_${t} PROPERTIES LABELS fuzz TIMEOUT 120)
  endforeach()
  add_custom_target(fuzz_all DEPENDS ${all_fuzz})
elseif(PRAY_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(fuzz_smoke smoke_test.cpp entries.cpp)
  target_include_directories(fuzz_smoke PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(fuzz_smoke PRIVATE ${PRAY_WARNINGS})
  target_link_libraries(fuzz_smoke PRIVATE pray_core ZLIB::ZLIB GTest::gtest GTest::gtest_main)
  gtest_discover_tests(fuzz_smoke PROPERTIES LABELS unit ENVIRONMENT
                       "PRAY_SOURCE_DIR=${PROJECT_SOURCE_DIR}" DISCOVERY_TIMEOUT 60)
endif()
