# cmake -DBUILD=<build dir> -DPREFIX=<fresh prefix> -DBACKEND=opencl|cpu -P install_check.cmake
# Installs the build into PREFIX, then renders with the installed binary from
# a folder outside the source and build trees, and checks the docs are there.
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${PREFIX}
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc})")
endif()
foreach(f bin/pray share/doc/pray/LICENSE share/doc/pray/README.md share/doc/pray/docs/cli.md
          share/doc/pray/docs/images/demo.png)
  if(NOT EXISTS ${PREFIX}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
set(away ${PREFIX}/elsewhere)
file(MAKE_DIRECTORY ${away})
execute_process(COMMAND ${PREFIX}/bin/pray render --scene cube:4 --size 32 --backend ${BACKEND}
                        --quiet --out ${away}/cube.png
                WORKING_DIRECTORY ${away} RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS ${away}/cube.png)
  message(FATAL_ERROR "the installed pray failed (${rc}): ${err}")
endif()
message(STATUS "installed into ${PREFIX}; ${BACKEND} rendered from ${away}")
