// The AVX2 + FMA path (compiled with -mavx2 -mfma only here).
#include "simd_kernels.hpp"

namespace trajrt::kernels {

const KernelTable& avx2_kernels() {
  // 2 vectors (16 output columns) x 6 rows: 12 accumulators of the 16 ymm registers.
  static const KernelTable table = make_table<xsimd::fma3<xsimd::avx2>, 2, 6>("avx2", scalar_kernels());
  return table;
}

}  // namespace trajrt::kernels
