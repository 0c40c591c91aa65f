# MPI tests (label mpi): pray under mpirun --oversubscribe, compared with
# single-process runs.  The executable itself is not an MPI program.
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(mpi_tests ${srcs} ${PROJECT_SOURCE_DIR}/tests/support/test_support.cpp)
target_include_directories(mpi_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_options(mpi_tests PRIVATE ${PRAY_WARNINGS})
target_link_libraries(mpi_tests PRIVATE pray_core GTest::gtest GTest::gtest_main)
add_dependencies(mpi_tests pray)
pray_test_defaults(mpi_tests)
gtest_discover_tests(mpi_tests PROPERTIES LABELS mpi RUN_SERIAL TRUE DISCOVERY_TIMEOUT 60)
