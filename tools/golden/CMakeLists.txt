# trajrt_golden: reads tpp-golden-1 files and compares trajrt against them
# (used by `trajrt check-golden` and the golden tests).
add_library(trajrt_golden STATIC
  golden_file.cpp
  golden_check.cpp
  json_array.cpp)
target_include_directories(trajrt_golden PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(trajrt_golden PUBLIC trajrt_runtime PRIVATE nlohmann_json::nlohmann_json)
trajrt_enable_warnings(trajrt_golden)
# Online golden files (tpp-online-golden-1): streamed through OnlinePredictor.
target_sources(trajrt_golden PRIVATE online_golden_check.cpp)
