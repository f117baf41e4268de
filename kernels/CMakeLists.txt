# trajrt_kernels: numeric kernels behind one KernelTable per instruction-set path,
# chosen at run time. Each SIMD path is its own translation unit with its own ISA
# flags; nothing else in the project is built with them.
add_library(trajrt_kernels STATIC
  scalar/scalar_kernels.cpp
  simd/avx2_kernels.cpp
  simd/avx512_kernels.cpp
  simd/avx512_bf16_kernels.cpp
  scalar/bf16_scalar.cpp
  dispatch.cpp)
target_include_directories(trajrt_kernels PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trajrt_kernels PRIVATE xsimd)
# GCC 12 flags xsimd's masked intrinsics as maybe-uninitialized (false positives).
set_source_files_properties(simd/avx2_kernels.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-Wno-maybe-uninitialized")
set_source_files_properties(simd/avx512_kernels.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512vl;-mavx512bw;-mfma;-Wno-maybe-uninitialized")
set_source_files_properties(simd/avx512_bf16_kernels.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512vl;-mavx512bw;-mavx512bf16;-Wno-maybe-uninitialized")
trajrt_enable_warnings(trajrt_kernels)
# The sanitizer build checks the kernels' heap accesses (the arena, its red zones, the
# packed weights) but not their stack: with stack instrumentation GCC keeps a micro-kernel's
# register block (24 vectors of accumulators) in a 6 kB instrumented stack frame, and every
# multiply-add goes through memory. The decoder then ran about 100 times slower than in
# Release, and the sanitizer stage spent most of its time there (a determinism test: 57 s
# with, 7 s without). The kernels' stack arrays are fixed register blocks and lane buffers,
# indexed by compile-time bounds.
# The libFuzzer build (clang) has the same cost and gets the same exception: there the
# decoder-heavy targets ran that many fewer inputs in their fixed time.
if(TRAJRT_SANITIZE)
  target_compile_options(trajrt_kernels PRIVATE --param=asan-stack=0)
elseif(TRAJRT_FUZZ)
  target_compile_options(trajrt_kernels PRIVATE -mllvm -asan-stack=0)
endif()
