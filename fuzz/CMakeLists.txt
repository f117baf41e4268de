# libFuzzer targets (cmake/TrajrtFuzz.cmake; TRAJRT_FUZZ=ON with clang only).
# `trajrt_fuzzers` builds them all; tools/fuzz.sh SECONDS builds the seed corpora and
# runs each target for SECONDS. The converted models are read at run time from
# $TRAJRT_FUZZ_MODELS (tools/fuzz.sh: build/models), else this build's models/.
# Numeric loops (the kernels, the decoder's step-0 table products) compare only sizes and
# loop counters: tracing those comparisons (trace-cmp, part of -fsanitize=fuzzer-no-link)
# gives the fuzzer nothing to solve and took two thirds of a model target's time. Their
# edges stay instrumented for coverage, and ASan and UBSan check them as before.
set_property(TARGET trajrt_kernels APPEND PROPERTY COMPILE_OPTIONS -fno-sanitize-coverage=trace-cmp)
set_source_files_properties(${PROJECT_SOURCE_DIR}/runtime/src/decoder_step0.cpp DIRECTORY ${PROJECT_SOURCE_DIR}/runtime
                            PROPERTIES COMPILE_OPTIONS -fno-sanitize-coverage=trace-cmp)

add_library(trajrt_fuzz_common STATIC fuzz_common.cpp)
target_link_libraries(trajrt_fuzz_common PUBLIC trajrt_runtime trajrt_data)
target_compile_definitions(trajrt_fuzz_common PUBLIC TRAJRT_FUZZ_DEFAULT_MODELS_DIR="${CMAKE_BINARY_DIR}/models")
trajrt_enable_warnings(trajrt_fuzz_common)

add_custom_target(trajrt_fuzzers)
foreach(name fuzz_model_load fuzz_model_mutate fuzz_eth_ucy fuzz_json_scene fuzz_online_step fuzz_trajectron_pickle)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE trajrt_fuzz_common)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  trajrt_enable_warnings(${name})
  add_dependencies(trajrt_fuzzers ${name})
endforeach()

# `fuzz`: every target for TRAJRT_FUZZ_SECONDS (default 60) each, via tools/fuzz.sh.
set(TRAJRT_FUZZ_SECONDS 60 CACHE STRING "Seconds per fuzz target for the `fuzz` target")
add_custom_target(fuzz
  COMMAND ${CMAKE_COMMAND} -E env TRAJRT_FUZZ_SKIP_BUILD=1 TRAJRT_FUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}
          ${CMAKE_SOURCE_DIR}/tools/fuzz.sh ${TRAJRT_FUZZ_SECONDS}
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  DEPENDS trajrt_fuzzers
  USES_TERMINAL)
