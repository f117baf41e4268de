// The scalar twin of the bf16 product (KernelTable::linear_packed_bf16): a bit-exact
// emulation of VDPBF16PS on W in PyTorch's [out, in] layout, rounded to bf16 and padded
// to an even `in`. The scalar path's bf16 entries; the reference the AVX-512 kernel is
// tested against.
#pragma once

#include <cstddef>
#include <cstdint>

namespace trajrt::kernels::bf16_scalar {

size_t packed_words(size_t out, size_t in);
void pack(const float* W, size_t out, size_t in, uint16_t* dst);
void linear(const float* x, size_t ldx, size_t rows, size_t in, const uint16_t* packed, const float* bias, size_t out,
            float* y, size_t ldy, bool accumulate);

}  // namespace trajrt::kernels::bf16_scalar
