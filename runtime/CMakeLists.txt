# trajrt_runtime: the public predictor API, the scene front end, the graph
# executor and the decoder rollout.
add_library(trajrt_runtime STATIC
  src/scene_inputs.cpp
  src/neighbor_grid.cpp
  src/agent_runtime.cpp
  src/graph_executor.cpp
  src/dynamics.cpp
  src/map_patch.cpp
  src/decoder_rollout.cpp
  src/decoder_step0.cpp
  src/encoder_workers.cpp
  src/worker_pool.cpp
  src/mode_pruning.cpp
  src/deadline.cpp
  src/prediction_writer.cpp
  src/precision.cpp
  src/predictor_core.cpp
  src/predictor.cpp)
# include/: the installed API; internal/: the scene front end, for trajrt's own
# tools and tests (never installed).
target_include_directories(trajrt_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                 ${CMAKE_CURRENT_SOURCE_DIR}/internal
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
find_package(Threads REQUIRED)
target_link_libraries(trajrt_runtime PUBLIC trajrt_graph trajrt_kernels Threads::Threads)
# Eigen (header-only) for the small fixed-size algebra (dynamics, sampling); private: no
# public header includes it.
target_link_libraries(trajrt_runtime PRIVATE Eigen3::Eigen)
trajrt_enable_warnings(trajrt_runtime)

# Online (streaming) prediction: window and incremental encoder modes.
target_sources(trajrt_runtime PRIVATE src/online_predictor.cpp)
target_sources(trajrt_runtime PRIVATE src/online_encoder.cpp src/online_birnn.cpp)

# The C API (trajrt/trajrt.h) over the C++ one.
target_sources(trajrt_runtime PRIVATE src/c_api.cpp)
