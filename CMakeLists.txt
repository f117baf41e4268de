cmake_minimum_required(VERSION 3.22)
project(trajrt VERSION 0.1.0 LANGUAGES CXX)

# Release (-O3 -DNDEBUG) unless the caller chose. No -march=native anywhere:
# kernels that need an ISA get per-file flags and runtime dispatch.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

set(TRAJRT_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH
    "Shared data folder holding trajectron/models (checkpoints + configs)")
set(TRAJRT_PYTHON /usr/bin/python3 CACHE FILEPATH
    "Python with torch, flatbuffers and numpy (Debian's, not pyenv's)")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(TrajrtSanitize)      # option TRAJRT_SANITIZE, before any target
include(TrajrtFuzz)          # option TRAJRT_FUZZ (clang, libFuzzer), before any target
include(TrajrtDependencies)
include(TrajrtWarnings)
include(TrajrtSchema)        # target trajrt_schema, generated C++ and Python
include(TrajrtConverter)     # bin/trajrt-convert wrapper

enable_testing()

add_subdirectory(kernels)
add_subdirectory(graph)
add_subdirectory(ops)      # the op kinds, part of trajrt_graph (ops/CMakeLists.txt)
add_subdirectory(runtime)
add_subdirectory(tools/golden)
add_subdirectory(tools/data)
add_subdirectory(tools/eval)
add_subdirectory(tools/cli)
# The benchmarks run from the Release build only: the sanitizer stages of tools/test.sh skip them.
option(TRAJRT_BUILD_BENCH "Build the Google Benchmark suites in bench/" ON)
if(TRAJRT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
include(TrajrtPackage)     # libtrajrt.{so,a}, install rules, CMake + pkg-config package
add_subdirectory(tests)
add_subdirectory(python)   # the Python package trajrt (option TRAJRT_PYTHON_PACKAGE)
if(TRAJRT_FUZZ)
  add_subdirectory(fuzz)   # libFuzzer targets (cmake/TrajrtFuzz.cmake)
endif()
