# trajrt_eval: the ETH/UCY evaluation (metrics as Trajectron++'s evaluate.py).
add_library(trajrt_eval STATIC
  gmm_mode.cpp
  kde.cpp
  evaluation.cpp
  datasets.cpp
  eval_json.cpp)
target_include_directories(trajrt_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(trajrt_eval PUBLIC trajrt_runtime trajrt_data)
# Eigen (header-only): the 2x2 algebra of the KDE and the GMM mode search.
target_link_libraries(trajrt_eval PRIVATE Eigen3::Eigen)
trajrt_enable_warnings(trajrt_eval)
target_link_libraries(trajrt_eval PUBLIC nlohmann_json::nlohmann_json)
