# One GoogleTest executable per label folder: tests/<label>/*_test.cpp.
# Labels (docs/architecture.md): unit, kernel (OpenCL under PoCL), mpi, slow.
find_package(GTest REQUIRED)
include(GoogleTest)

# Paths the tests need are compiled in (tests/support/test_support.cpp sets
# them as environment defaults at start-up), so that a test binary run by
# hand behaves as under CTest.
function(pray_test_defaults target)
  target_compile_definitions(${target} PRIVATE
    PRAY_TEST_BINARY="$<TARGET_FILE:pray>" PRAY_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PRAY_TEST_POCL_CACHE="${PROJECT_BINARY_DIR}/pocl-cache" PRAY_TEST_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endfunction()

set(PRAY_TEST_LABELS unit slow)
if(PRAY_WITH_OPENCL)
  list(APPEND PRAY_TEST_LABELS kernel)
endif()
foreach(label ${PRAY_TEST_LABELS})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${label}/*_test.cpp)
  if(srcs)
    add_executable(${label}_tests ${srcs} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp
                   ${CMAKE_CURRENT_SOURCE_DIR}/support/stability_cases.cpp)
    target_include_directories(${label}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
    target_compile_options(${label}_tests PRIVATE ${PRAY_WARNINGS})
    target_link_libraries(${label}_tests PRIVATE pray_core GTest::gtest GTest::gtest_main)
    pray_test_defaults(${label}_tests)
    if(hwy_FOUND)  # ray_lanes_test forces each vector target in turn
      target_compile_definitions(${label}_tests PRIVATE PRAY_WITH_HWY=1)
    endif()
    add_dependencies(${label}_tests pray)
    gtest_discover_tests(${label}_tests PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

if(PRAY_WITH_MPI)
  add_subdirectory(mpi)
endif()

# Checks on the tree itself (docs/architecture.md): every include points down
# the layer list, and the sources are as clang-format writes them.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Layering.IncludesPointDown
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/check_layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME Format.TreeIsClangFormatted COMMAND ${PROJECT_SOURCE_DIR}/tools/check_format.sh)
# The study scripts start and import tools/praytools, not each other through sys.path.
add_test(NAME Tools.StudyScriptsStart
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/check_tools.py ${PROJECT_SOURCE_DIR})
set_tests_properties(Layering.IncludesPointDown Format.TreeIsClangFormatted Tools.StudyScriptsStart
                     PROPERTIES LABELS unit)

# cmake --install into a fresh prefix, then the installed binary renders from
# outside both trees (its kernels are compiled in) and its docs are there.
if(PRAY_WITH_OPENCL)
  set(PRAY_INSTALL_CHECK_BACKEND opencl)
else()
  set(PRAY_INSTALL_CHECK_BACKEND cpu)
endif()
add_test(NAME Install.TheInstalledBinaryRendersWithItsKernelsAndDocs
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR}
                 -DPREFIX=${PROJECT_BINARY_DIR}/install-check
                 -DBACKEND=${PRAY_INSTALL_CHECK_BACKEND}
                 -P ${PROJECT_SOURCE_DIR}/cmake/install_check.cmake)
set_tests_properties(Install.TheInstalledBinaryRendersWithItsKernelsAndDocs PROPERTIES
                     LABELS unit ENVIRONMENT "POCL_CACHE_DIR=${PROJECT_BINARY_DIR}/pocl-cache")

# Not a test: the per-method table of the stability suite (docs/accuracy.md).
add_executable(stability_report tools/stability_report.cpp support/stability_cases.cpp)
target_include_directories(stability_report PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_options(stability_report PRIVATE ${PRAY_WARNINGS})
target_link_libraries(stability_report PRIVATE pray_core)

# Not a test: per-device projection time of the three schemes with P devices
# (Tables 5.7-5.9 at cluster scale; tools/balance_study.py).
add_executable(projection_study tools/projection_study.cpp)
target_compile_options(projection_study PRIVATE ${PRAY_WARNINGS})
target_link_libraries(projection_study PRIVATE pray_core)

# Not a test: the master's planning time for P devices by part, against the image size
# (docs/benchmarks/cluster/NOTES.md).
add_executable(plan_study tools/plan_study.cpp)
target_compile_options(plan_study PRIVATE ${PRAY_WARNINGS})
target_link_libraries(plan_study PRIVATE pray_core)

# Not a test: the time to read (parse) mesh files, best of N (docs/benchmarks/loading/NOTES.md,
# .vtu against legacy .vtk).
add_executable(read_time tools/read_time.cpp)
target_compile_options(read_time PRIVATE ${PRAY_WARNINGS})
target_link_libraries(read_time PRIVATE pray_core)
