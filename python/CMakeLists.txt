# The Python package `pray` (python/pray) and its compiled half, the module
# pray._pray over pray_core.  In the build folder the package is assembled
# as python/pray/ (the .py files copied beside the module), where the tests
# import it; `pip install .` (pyproject.toml) installs the same files.
# pybind11 would add -flto unless the project decides (pray_core is not built with it).
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
pybind11_add_module(_pray MODULE src/module.cpp)
target_link_libraries(_pray PRIVATE pray_core)
# pray_core's symbols stay inside the module: its calls bind directly (no
# PLT), as in the CLI, and nothing it holds is interposed by another library.
target_link_options(_pray PRIVATE -Wl,--exclude-libs,ALL)
target_compile_options(_pray PRIVATE ${PRAY_WARNINGS})
set(PRAY_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/pray)
set_target_properties(_pray PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PRAY_PACKAGE_DIR})
install(TARGETS _pray LIBRARY DESTINATION pray COMPONENT python)

file(GLOB PRAY_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pray/*.py)
set(PRAY_PY_COPIES)
foreach(source ${PRAY_PY_SOURCES})
  get_filename_component(name ${source} NAME)
  add_custom_command(OUTPUT ${PRAY_PACKAGE_DIR}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${source} ${PRAY_PACKAGE_DIR}/${name}
                     DEPENDS ${source})
  list(APPEND PRAY_PY_COPIES ${PRAY_PACKAGE_DIR}/${name})
endforeach()
add_custom_target(pray_python_package ALL DEPENDS ${PRAY_PY_COPIES})
add_dependencies(_pray pray_python_package)

# The package's tests (label python), one CTest test a file, with the
# Python the module was built for; they compare with the CLI's images.
if(PRAY_BUILD_TESTS)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy"
                  RESULT_VARIABLE PRAY_PYTHON_NUMPY OUTPUT_QUIET ERROR_QUIET)
  if(NOT PRAY_PYTHON_NUMPY EQUAL 0)
    message(WARNING "${Python_EXECUTABLE} has no numpy: the Python tests are left out "
                    "(Debian: python3-numpy)")
  else()
    file(GLOB PRAY_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
    foreach(test ${PRAY_PY_TESTS})
      get_filename_component(name ${test} NAME_WE)
      add_test(NAME Python.${name}
               COMMAND ${Python_EXECUTABLE} -m unittest -v ${name}
               WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/tests)
      set_tests_properties(Python.${name} PROPERTIES LABELS python
        ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};PRAY_TEST_BINARY=$<TARGET_FILE:pray>;PRAY_TEST_SOURCE_DIR=${PROJECT_SOURCE_DIR};POCL_CACHE_DIR=${PROJECT_BINARY_DIR}/pocl-cache;PYTHONDONTWRITEBYTECODE=1")
    endforeach()
    # The example runs (small), with pyvista where installed, else its NumPy grid.
    add_test(NAME Python.example_orbit_and_series
             COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/examples/orbit_and_series.py
                     ${CMAKE_CURRENT_BINARY_DIR}/example_out --size 48 --steps 3)
    set_tests_properties(Python.example_orbit_and_series PROPERTIES LABELS python
      ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};POCL_CACHE_DIR=${PROJECT_BINARY_DIR}/pocl-cache;PYTHONDONTWRITEBYTECODE=1"
      PASS_REGULAR_EXPRESSION "6 frames in .*set up 1 time")
  endif()
endif()
