# trajrt_data: scenes read from files (raw ETH/UCY tracker files, Trajectron++'s
# processed .pkl environments through a restricted pickle reader).
add_library(trajrt_data STATIC
  owned_scene.cpp
  eth_ucy_reader.cpp
  synthetic_scene.cpp
  pickle_vm.cpp
  trajectron_pickle_reader.cpp
  scene_model_check.cpp)
target_include_directories(trajrt_data PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(trajrt_data PUBLIC trajrt_runtime)
trajrt_enable_warnings(trajrt_data)

# The JSON scene format (docs/scene_format.md).
target_sources(trajrt_data PRIVATE json_scene_reader.cpp scene_file.cpp)
target_link_libraries(trajrt_data PRIVATE nlohmann_json::nlohmann_json)
