# Google Benchmark suites (not run by the tests: `build/bin/<name>`).
add_executable(kernels_benchmark kernels_benchmark.cpp)
target_link_libraries(kernels_benchmark PRIVATE trajrt_kernels benchmark::benchmark)
trajrt_enable_warnings(kernels_benchmark)

add_executable(predict_benchmark predict_benchmark.cpp)
target_link_libraries(predict_benchmark PRIVATE trajrt_runtime trajrt_data benchmark::benchmark)
target_compile_definitions(predict_benchmark PRIVATE
  TRAJRT_DEFAULT_BENCH_MODEL="${CMAKE_BINARY_DIR}/models/eth_vel.trajrt")
trajrt_enable_warnings(predict_benchmark)

add_executable(online_benchmark online_benchmark.cpp)
target_link_libraries(online_benchmark PRIVATE trajrt_runtime trajrt_data benchmark::benchmark)
target_compile_definitions(online_benchmark PRIVATE
  TRAJRT_DEFAULT_BENCH_MODEL="${CMAKE_BINARY_DIR}/models/eth_vel.trajrt")
trajrt_enable_warnings(online_benchmark)

# ML ADE/FDE of the online modes on the streamed ETH/UCY test scenes (docs/results/online.md).
add_executable(online_accuracy online_accuracy.cpp)
target_link_libraries(online_accuracy PRIVATE trajrt_runtime trajrt_data)
trajrt_enable_warnings(online_accuracy)
