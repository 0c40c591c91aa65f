# The OpenCL sources are embedded in the binary (one translation unit of raw
# string literals, generated at build time with kernels/shared/*.h inlined),
# so build/pray and an installed pray need no source tree at run time.
file(GLOB PRAY_CL_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cl)
file(GLOB PRAY_CL_SHARED CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shared/*.h)
set(PRAY_EMBED_OUT ${CMAKE_CURRENT_BINARY_DIR}/kernel_sources.cpp)
add_custom_command(
  OUTPUT ${PRAY_EMBED_OUT}
  COMMAND ${CMAKE_COMMAND} -DOUT=${PRAY_EMBED_OUT} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_kernels.cmake
  DEPENDS ${PRAY_CL_FILES} ${PRAY_CL_SHARED} ${PROJECT_SOURCE_DIR}/cmake/embed_kernels.cmake
  COMMENT "Embedding OpenCL kernels")
add_library(pray_kernel_sources STATIC ${PRAY_EMBED_OUT})
target_include_directories(pray_kernel_sources PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
