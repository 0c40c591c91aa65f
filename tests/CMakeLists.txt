# One GoogleTest executable per label folder: tests/<label>/*_test.cpp.
# Labels (DESIGN.md): unit, kernel (OpenCL under PoCL), mpi, slow.
find_package(GTest REQUIRED)
include(GoogleTest)

set(PRAY_TEST_ENV "POCL_CACHE_DIR=${PROJECT_BINARY_DIR}/pocl-cache"
    "PRAY_BINARY=$<TARGET_FILE:pray>" "PRAY_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

set(PRAY_TEST_LABELS unit slow)
if(PRAY_WITH_OPENCL)
  list(APPEND PRAY_TEST_LABELS kernel)
endif()
foreach(label ${PRAY_TEST_LABELS})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${label}/*_test.cpp)
  if(srcs)
    add_executable(${label}_tests ${srcs} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp)
    target_include_directories(${label}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
    target_compile_options(${label}_tests PRIVATE ${PRAY_WARNINGS})
    target_link_libraries(${label}_tests PRIVATE pray_core GTest::gtest GTest::gtest_main)
    add_dependencies(${label}_tests pray)
    gtest_discover_tests(${label}_tests PROPERTIES LABELS ${label} ENVIRONMENT "${PRAY_TEST_ENV}"
                         DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

if(PRAY_WITH_MPI)
  add_subdirectory(mpi)
endif()
