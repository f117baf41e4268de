// The AVX-512 path (compiled with -mavx512f -mavx512dq -mavx512vl -mavx512bw -mfma only here).
#include "simd_kernels.hpp"

namespace trajrt::kernels {

const KernelTable& avx512_kernels() {
  // 4 vectors (64 output columns) x 6 rows: 24 accumulators of the 32 zmm registers.
  static const KernelTable table = make_table<xsimd::avx512f, 4, 6>("avx512", scalar_kernels());
  return table;
}

}  // namespace trajrt::kernels
