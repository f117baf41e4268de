# The Python package `trajrt` (pybind11 over the C++ API; docs/python.md):
#
#   build/python-package/trajrt/   the importable package in the build tree
#                                  (PYTHONPATH=build/python-package): _core.*.so
#                                  and copies of python/trajrt/*.py
#   P/lib/python3/dist-packages/trajrt/   after `cmake --install build --prefix P`
#                                  (Debian's python finds it there for P = /usr)
#
# Built with Debian's /usr/bin/python3 (TRAJRT_PYTHON) and pybind11-dev; ON by
# default when both are found, OFF by default in sanitizer and fuzz builds (an
# instrumented extension cannot load into an uninstrumented python).
set(Python_EXECUTABLE ${TRAJRT_PYTHON})
find_package(Python 3 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
if(Python_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
set(_trajrt_python_found OFF)
if(Python_FOUND AND pybind11_FOUND)
  set(_trajrt_python_found ON)
endif()
set(_trajrt_python_default ${_trajrt_python_found})
if(TRAJRT_SANITIZE OR TRAJRT_SANITIZE_THREAD OR TRAJRT_FUZZ)
  set(_trajrt_python_default OFF)
endif()
option(TRAJRT_PYTHON_PACKAGE "Build the Python package trajrt (pybind11)" ${_trajrt_python_default})
if(NOT TRAJRT_PYTHON_PACKAGE)
  message(STATUS "trajrt: Python package off (pybind11 found: ${pybind11_FOUND}, Python dev: ${Python_FOUND})")
  return()
endif()
if(NOT _trajrt_python_found)
  message(FATAL_ERROR "TRAJRT_PYTHON_PACKAGE needs pybind11-dev and python3-dev for ${TRAJRT_PYTHON}")
endif()

set(TRAJRT_PYPKG_DIR ${CMAKE_BINARY_DIR}/python-package/trajrt)
pybind11_add_module(trajrt_python MODULE
  src/module.cpp
  src/errors.cpp
  src/scene_convert.cpp
  src/outputs.cpp
  src/evaluator.cpp)
set_target_properties(trajrt_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${TRAJRT_PYPKG_DIR})
target_link_libraries(trajrt_python PRIVATE trajrt_eval trajrt_data trajrt_runtime)
# The static libraries end up in a shared object.
set_target_properties(trajrt_data trajrt_eval PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The pure-Python modules, copied beside _core (configure_file re-runs on change).
file(GLOB _trajrt_py_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/trajrt/*.py)
foreach(src IN LISTS _trajrt_py_sources)
  get_filename_component(name ${src} NAME)
  configure_file(${src} ${TRAJRT_PYPKG_DIR}/${name} COPYONLY)
endforeach()

# _paths.py: where trajrt.convert finds the converter package (and the generated
# FlatBuffers code), relative to the package folder. Build tree: the sources.
set(TRAJRT_PY_CONVERTER_PATHS "'${CMAKE_SOURCE_DIR}/converter', '${TRAJRT_PYTHON_DIR}'")
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/paths.py.in ${TRAJRT_PYPKG_DIR}/_paths.py @ONLY)

# Installed: P/lib/python3/dist-packages/trajrt, the converter in P/share/trajrt/python.
set(TRAJRT_PY_INSTALL_DIR lib/python3/dist-packages/trajrt)
file(RELATIVE_PATH _pkg_to_converter /${TRAJRT_PY_INSTALL_DIR} /${CMAKE_INSTALL_DATADIR}/trajrt/python)
set(TRAJRT_PY_CONVERTER_PATHS "'${_pkg_to_converter}'")
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/paths.py.in ${CMAKE_BINARY_DIR}/package/python/_paths.py @ONLY)
install(TARGETS trajrt_python LIBRARY DESTINATION ${TRAJRT_PY_INSTALL_DIR})
install(FILES ${_trajrt_py_sources} ${CMAKE_BINARY_DIR}/package/python/_paths.py DESTINATION ${TRAJRT_PY_INSTALL_DIR})

# pytest suite (python/tests): exit code 5 (no test collected) fails like any other.
add_test(NAME python.pytest
         COMMAND ${CMAKE_COMMAND} -E env
                 PYTHONPATH=${CMAKE_BINARY_DIR}/python-package
                 TRAJRT_BUILD_DIR=${CMAKE_BINARY_DIR}
                 TRAJRT_SHARED_DIR=${TRAJRT_SHARED_DIR}
                 ${TRAJRT_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
         # `python -m` puts the working folder first on sys.path: not build/python, whose
         # `trajrt` is the converter's generated FlatBuffers package (trajrt.fb).
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR}/python-package)
set_tests_properties(python.pytest PROPERTIES FIXTURES_REQUIRED convert_models LABELS python TIMEOUT 900)
