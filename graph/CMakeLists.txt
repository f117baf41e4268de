# trajrt_graph: the model file (mmap + checks) and the in-memory model graph.
add_library(trajrt_graph STATIC
  src/status.cpp
  src/model_file.cpp
  src/validate_model.cpp
  src/validate_roles.cpp
  src/graph_flops.cpp
  src/model_budget.cpp
  src/model.cpp
  src/inspect.cpp
  src/arena_planner.cpp
  src/graph_rewrites.cpp)
# include/: the installed API (model.h, status.h, export.h); internal/: the graph
# description, the file checks, the planner and the rewrites, for trajrt's own
# targets, tools and tests only (never installed).
target_include_directories(trajrt_graph PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                               ${CMAKE_CURRENT_SOURCE_DIR}/internal)
target_link_libraries(trajrt_graph
  PUBLIC trajrt_schema
  PRIVATE nlohmann_json::nlohmann_json)
trajrt_enable_warnings(trajrt_graph)
