# TRAJRT_FUZZ=ON: libFuzzer build (clang only). Every target is compiled with
# -fsanitize=fuzzer-no-link,address,undefined (the libraries are instrumented for
# coverage), the fuzz targets in fuzz/ link -fsanitize=fuzzer. Use a separate
# build dir:
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DTRAJRT_FUZZ=ON
#   cmake --build build-fuzz --target trajrt_fuzzers
#   tools/fuzz.sh 60
# Included before any target (like TrajrtSanitize); fuzz/ is added at the end of
# the top-level CMakeLists.txt only when the option is on.
option(TRAJRT_FUZZ "Build the libFuzzer targets in fuzz/ (clang; ASan + UBSan)" OFF)

if(TRAJRT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TRAJRT_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  if(TRAJRT_SANITIZE)
    message(FATAL_ERROR "TRAJRT_FUZZ already builds with ASan + UBSan; leave TRAJRT_SANITIZE off")
  endif()
  set(_trajrt_fuzz_flags
      -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_compile_options(${_trajrt_fuzz_flags})
  add_link_options(-fsanitize=address,undefined)
  message(STATUS "trajrt: libFuzzer build (fuzzer-no-link, address, undefined)")
endif()
