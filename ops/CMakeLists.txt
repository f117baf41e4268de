# The op kinds, one file each (ops/src/<kind>_op.cpp: load-time check, prepare, run),
# and their registry. They are part of trajrt_graph: the loader (graph) runs their
# checks and the executor (runtime) their prepare and run, so the op library sits
# between the kernels and both: kernels <- graph (with ops) <- runtime.
target_sources(trajrt_graph PRIVATE
  src/op_check.cpp
  src/registry.cpp
  src/linear_op.cpp
  src/lstm_op.cpp
  src/gru_cell_op.cpp
  src/concat_op.cpp
  src/stack_op.cpp
  src/relu_op.cpp
  src/leaky_relu_op.cpp
  src/tanh_op.cpp
  src/flatten_op.cpp
  src/scale_op.cpp
  src/additive_attention_op.cpp
  src/conv2d_op.cpp
  src/edge_influence_combine_ops.cpp)
target_include_directories(trajrt_graph PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(trajrt_graph PUBLIC trajrt_kernels)
