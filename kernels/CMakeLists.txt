# trajrt_kernels: numeric kernels behind one KernelTable per instruction-set path.
add_library(trajrt_kernels STATIC
  scalar/scalar_kernels.cpp)
target_include_directories(trajrt_kernels PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
trajrt_enable_warnings(trajrt_kernels)
