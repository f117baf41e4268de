// The AVX-512 path (compiled with -mavx512f -mavx512dq -mavx512vl -mavx512bw -mfma only here).
// GCC 12 warns inside its own _mm512_min_ps/_mm512_max_ps (the _mm512_undefined_ps()
// pass-through of an all-ones mask), a known false positive of its headers.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#include "simd_kernels.hpp"
#pragma GCC diagnostic pop

namespace trajrt::kernels {

const KernelTable& avx512_kernels() {
  // 4 vectors (64 output columns) x 6 rows: 24 accumulators of the 32 zmm registers.
  static const KernelTable table = make_table<xsimd::avx512f, 4, 6>("avx512", scalar_kernels());
  return table;
}

}  // namespace trajrt::kernels
