// The bf16 product of the "avx512" path on CPUs with avx512_bf16 (compiled with
// -mavx512bf16 and the AVX-512 base flags only here; dispatch.cpp lists this table only
// when the CPU reports the feature).
//
// W is packed once into panels of NV x 16 output columns; within a panel each k pair
// (2p, 2p+1) of a column is one 32-bit word (bf16 of k = 2p low, 2p+1 high), the operand
// VDPBF16PS multiplies lane by lane: panel[(p * NR + c) * 2 + e] = bf16(W[c][2p + e]).
// A block of MR rows of x is rounded to bf16 pairs once (VCVTNE2PS2BF16, bit for bit
// bf16_round_input) into a stack buffer and reused by every panel. One k-pair step
// loads NV vectors of W and broadcasts one x pair per row into MR x NV fp32 accumulators.
#include <immintrin.h>

#include "trajrt/kernels/bf16.h"
#include "trajrt/kernels/kernel_table.h"

namespace trajrt::kernels {

const KernelTable& avx512_kernels();

namespace {

constexpr size_t kLanes = 16, kNV = 4, kNR = kNV * kLanes, kMR = 6;

size_t pairs(size_t in) { return (in + 1) / 2; }
size_t panels(size_t out) { return (out + kNR - 1) / kNR; }
size_t packed_words(size_t out, size_t in) { return panels(out) * pairs(in) * kNR * 2; }

void pack(const float* W, size_t out, size_t in, uint16_t* dst) {
  const size_t np = pairs(in);
  for (size_t pn = 0; pn < panels(out); ++pn)
    for (size_t p = 0; p < np; ++p)
      for (size_t c = 0; c < kNR; ++c)
        for (size_t e = 0; e < 2; ++e) {
          const size_t o = pn * kNR + c, k = 2 * p + e;
          dst[((pn * np + p) * kNR + c) * 2 + e] = o < out && k < in ? bf16_round(W[o * in + k]) : 0;
        }
}

// Rows [0, n) of x as bf16 k pairs (k = 2p low, 2p + 1 high), each row padded with zeros
// to a whole number of 16 pairs; row r starts at dst + r * stride. VCVTNE2PS2BF16 rounds 32
// floats per instruction (to nearest even, fp32 denormals as zero: bf16_round_input) and
// lays them out as 16 consecutive pairs, the microkernel's operand as it is.
void round_rows(const float* x, size_t ldx, size_t n, size_t in, uint32_t* dst, size_t stride) {
  auto mask = [](size_t left) { return static_cast<__mmask16>(left >= kLanes ? 0xffffu : (1u << left) - 1u); };
  for (size_t r = 0; r < n; ++r)
    for (size_t i = 0; i < in; i += 2 * kLanes) {
      const size_t left = in - i;
      const __m512 lo = _mm512_maskz_loadu_ps(mask(left), x + r * ldx + i);
      const __m512 hi = _mm512_maskz_loadu_ps(left > kLanes ? mask(left - kLanes) : 0, x + r * ldx + i + kLanes);
      _mm512_storeu_si512(dst + r * stride + i / 2,
                          (__m512i)_mm512_cvtne2ps_pbh(hi, lo));  // (the file casts bf16 vectors so)
    }
}

template <size_t MR>
void micro_kernel(const uint32_t* xp, size_t xstride, size_t np, const uint16_t* panel, const float* bias, size_t cols,
                  float* y, size_t ldy, bool accumulate) {
  __m512 acc[MR][kNV];
  for (size_t r = 0; r < MR; ++r)
    for (size_t v = 0; v < kNV; ++v) acc[r][v] = _mm512_setzero_ps();
  for (size_t p = 0; p < np; ++p) {
    __m512bh w[kNV];
    for (size_t v = 0; v < kNV; ++v) w[v] = (__m512bh)_mm512_loadu_si512(panel + (p * kNR + v * kLanes) * 2);
    for (size_t r = 0; r < MR; ++r) {
      const __m512bh xr = (__m512bh)_mm512_set1_epi32(static_cast<int>(xp[r * xstride + p]));
      for (size_t v = 0; v < kNV; ++v) acc[r][v] = _mm512_dpbf16_ps(acc[r][v], xr, w[v]);
    }
  }
  // The same sums in the same order as the scalar twin: acc, + bias, + y.
  alignas(64) float tmp[kNR];
  for (size_t r = 0; r < MR; ++r) {
    float* yr = y + r * ldy;
    if (cols == kNR) {
      for (size_t v = 0; v < kNV; ++v) {
        __m512 o = acc[r][v];
        if (bias) o = _mm512_add_ps(o, _mm512_loadu_ps(bias + v * kLanes));
        if (accumulate) o = _mm512_add_ps(o, _mm512_loadu_ps(yr + v * kLanes));
        _mm512_storeu_ps(yr + v * kLanes, o);
      }
      continue;
    }
    for (size_t v = 0; v < kNV; ++v) _mm512_store_ps(tmp + v * kLanes, acc[r][v]);
    for (size_t c = 0; c < cols; ++c) {
      float out = tmp[c];
      if (bias) out += bias[c];
      yr[c] = accumulate ? yr[c] + out : out;
    }
  }
}

// The micro-kernel for a block of n rows (1..kMR), chosen once per block.
using MicroKernel = void (*)(const uint32_t*, size_t, size_t, const uint16_t*, const float*, size_t, float*, size_t,
                             bool);
constexpr MicroKernel kMicroKernelOfRows[kMR + 1] = {nullptr,         micro_kernel<1>, micro_kernel<2>, micro_kernel<3>,
                                                     micro_kernel<4>, micro_kernel<5>, micro_kernel<6>};
static_assert(kMR == 6, "one micro-kernel per row count up to kMR");

void linear_packed_bf16(const float* x, size_t ldx, size_t rows, size_t in, const uint16_t* packed, const float* bias,
                        size_t out, float* y, size_t ldy, bool accumulate) {
  static_assert(kMaxBf16Inner % (2 * kLanes) == 0, "rows are rounded 32 floats at a time");
  alignas(64) uint32_t xp[kMR * kMaxBf16Inner / 2];
  const size_t stride = (in + 2 * kLanes - 1) / (2 * kLanes) * kLanes, np = pairs(in);  // whole 16-pair words
  for (size_t r = 0; r < rows; r += kMR) {
    const size_t n = rows - r < kMR ? rows - r : kMR;
    round_rows(x + r * ldx, ldx, n, in, xp, stride);
    for (size_t pn = 0; pn < panels(out); ++pn) {
      const size_t c0 = pn * kNR, cols = out - c0 < kNR ? out - c0 : kNR;
      kMicroKernelOfRows[n](xp, stride, np, packed + pn * np * kNR * 2, bias ? bias + c0 : nullptr, cols,
                            y + r * ldy + c0, ldy, accumulate);
    }
  }
}

}  // namespace

const KernelTable& avx512_bf16_kernels() {
  static const KernelTable table = [] {
    KernelTable t = avx512_kernels();
    t.packed_bf16_words = &packed_words;
    t.pack_linear_bf16 = &pack;
    t.linear_packed_bf16 = &linear_packed_bf16;
    return t;
  }();
  return table;
}

}  // namespace trajrt::kernels
