// The SIMD kernels, written once over an xsimd architecture and instantiated in
// one translation unit per instruction set (avx512_kernels.cpp, avx2_kernels.cpp),
// each compiled with its own flags. Include only from those TUs.
//
// linear_packed: a register-blocked micro-kernel. W is pre-packed (pack_linear) into
// panels of NR = NV vectors of output columns, each panel [in][NR] contiguous and
// zero-padded, so one k step loads NV vectors of W and broadcasts one x per row:
// MR x NV accumulators stay in registers for the whole reduction.
//
// Everything here sits in an anonymous namespace: inline code compiled with AVX-512
// flags must never be merged by the linker into code that runs on other CPUs.
#pragma once

#include <cstddef>
#include <cstring>

#include <xsimd/xsimd.hpp>

#include "trajrt/kernels/kernel_table.h"

namespace trajrt::kernels {
namespace {

template <class A>
struct Simd {
  using B = xsimd::batch<float, A>;
  static constexpr size_t W = B::size;

  static size_t min_sz(size_t a, size_t b) { return a < b ? a : b; }
};

// NV vectors of output columns per panel, MR rows per register block.
template <class A, size_t NV>
struct Packing {
  static constexpr size_t NR = NV * Simd<A>::W;
  static size_t panels(size_t out) { return (out + NR - 1) / NR; }
  static size_t packed_floats(size_t out, size_t in) { return panels(out) * in * NR; }

  static void pack(const float* W, size_t out, size_t in, float* dst) {
    for (size_t p = 0; p < panels(out); ++p)
      for (size_t i = 0; i < in; ++i)
        for (size_t c = 0; c < NR; ++c) {
          const size_t o = p * NR + c;
          dst[(p * in + i) * NR + c] = o < out ? W[o * in + i] : 0.f;
        }
  }
};

template <class A, size_t NV, size_t MR>
inline void micro_kernel(const float* x, size_t ldx, size_t in, const float* panel, const float* bias,
                         size_t cols, float* y, size_t ldy, bool accumulate) {
  using B = typename Simd<A>::B;
  constexpr size_t W = Simd<A>::W;
  B acc[MR][NV];
  for (size_t r = 0; r < MR; ++r)
    for (size_t v = 0; v < NV; ++v) acc[r][v] = B(0.f);
  for (size_t k = 0; k < in; ++k) {
    B w[NV];
    for (size_t v = 0; v < NV; ++v) w[v] = B::load_unaligned(panel + k * NV * W + v * W);
    for (size_t r = 0; r < MR; ++r) {
      const B xr(x[r * ldx + k]);
      for (size_t v = 0; v < NV; ++v) acc[r][v] = xsimd::fma(xr, w[v], acc[r][v]);
    }
  }
  alignas(64) float tmp[NV * W];
  for (size_t r = 0; r < MR; ++r) {
    float* yr = y + r * ldy;
    if (cols == NV * W) {
      for (size_t v = 0; v < NV; ++v) {
        B out = acc[r][v];
        if (bias) out += B::load_unaligned(bias + v * W);
        if (accumulate) out += B::load_unaligned(yr + v * W);
        out.store_unaligned(yr + v * W);
      }
    } else {  // the last, partial panel
      for (size_t v = 0; v < NV; ++v) acc[r][v].store_aligned(tmp + v * W);
      for (size_t c = 0; c < cols; ++c) {
        float out = tmp[c] + (bias ? bias[c] : 0.f);
        yr[c] = accumulate ? yr[c] + out : out;
      }
    }
  }
}

template <class A, size_t NV, size_t MR>
void linear_packed(const float* x, size_t ldx, size_t rows, size_t in, const float* packed, const float* bias,
                   size_t out, float* y, size_t ldy, bool accumulate) {
  using P = Packing<A, NV>;
  for (size_t p = 0; p < P::panels(out); ++p) {
    const float* panel = packed + p * in * P::NR;
    const size_t c0 = p * P::NR;
    const size_t cols = Simd<A>::min_sz(P::NR, out - c0);
    const float* b = bias ? bias + c0 : nullptr;
    size_t r = 0;
    for (; r + MR <= rows; r += MR)
      micro_kernel<A, NV, MR>(x + r * ldx, ldx, in, panel, b, cols, y + r * ldy + c0, ldy, accumulate);
    switch (rows - r) {  // row tail
      case 0: break;
      case 1: micro_kernel<A, NV, 1>(x + r * ldx, ldx, in, panel, b, cols, y + r * ldy + c0, ldy, accumulate); break;
      case 2: micro_kernel<A, NV, 2>(x + r * ldx, ldx, in, panel, b, cols, y + r * ldy + c0, ldy, accumulate); break;
      case 3: micro_kernel<A, NV, 3>(x + r * ldx, ldx, in, panel, b, cols, y + r * ldy + c0, ldy, accumulate); break;
      case 4: micro_kernel<A, NV, 4>(x + r * ldx, ldx, in, panel, b, cols, y + r * ldy + c0, ldy, accumulate); break;
      default: micro_kernel<A, NV, 5>(x + r * ldx, ldx, in, panel, b, cols, y + r * ldy + c0, ldy, accumulate); break;
    }
  }
}

// Elementwise activations over n floats, vector body and scalar-through-vector tail.
template <class A, class F>
inline void map_inplace(float* x, size_t n, F f) {
  using B = typename Simd<A>::B;
  constexpr size_t W = Simd<A>::W;
  size_t i = 0;
  for (; i + W <= n; i += W) f(B::load_unaligned(x + i)).store_unaligned(x + i);
  if (i < n) {
    alignas(64) float tmp[W] = {};
    std::memcpy(tmp, x + i, (n - i) * sizeof(float));
    f(B::load_aligned(tmp)).store_aligned(tmp);
    std::memcpy(x + i, tmp, (n - i) * sizeof(float));
  }
}

template <class A>
inline typename Simd<A>::B sigmoid(const typename Simd<A>::B& v) {
  using B = typename Simd<A>::B;
  return B(1.f) / (B(1.f) + xsimd::exp(-v));
}

template <class A>
void tanh_inplace(float* x, size_t n) {
  map_inplace<A>(x, n, [](const typename Simd<A>::B& v) { return xsimd::tanh(v); });
}

template <class A>
void relu(float* x, size_t n) {
  map_inplace<A>(x, n, [](const typename Simd<A>::B& v) { return xsimd::max(v, typename Simd<A>::B(0.f)); });
}

template <class A>
void leaky_relu(float* x, size_t n, float slope) {
  using B = typename Simd<A>::B;
  map_inplace<A>(x, n, [slope](const B& v) { return xsimd::select(v >= B(0.f), v, v * B(slope)); });
}

template <class A>
void lstm_cell(const float* gates, size_t rows, size_t H, const unsigned char* active, float* h, float* c) {
  using B = typename Simd<A>::B;
  constexpr size_t W = Simd<A>::W;
  for (size_t r = 0; r < rows; ++r) {
    if (active && !active[r]) continue;
    const float* g = gates + r * 4 * H;
    float* hr = h + r * H;
    float* cr = c + r * H;
    size_t j = 0;
    for (; j + W <= H; j += W) {
      const B i_g = sigmoid<A>(B::load_unaligned(g + j));
      const B f_g = sigmoid<A>(B::load_unaligned(g + H + j));
      const B g_g = xsimd::tanh(B::load_unaligned(g + 2 * H + j));
      const B o_g = sigmoid<A>(B::load_unaligned(g + 3 * H + j));
      const B cn = f_g * B::load_unaligned(cr + j) + i_g * g_g;
      cn.store_unaligned(cr + j);
      (o_g * xsimd::tanh(cn)).store_unaligned(hr + j);
    }
    for (; j < H; ++j) {  // hidden sizes are multiples of 16 in practice
      auto sg = [](float v) { return 1.f / (1.f + xsimd::exp(B(-v)).get(0)); };
      const float cn = sg(g[H + j]) * cr[j] + sg(g[j]) * xsimd::tanh(B(g[2 * H + j])).get(0);
      cr[j] = cn;
      hr[j] = sg(g[3 * H + j]) * xsimd::tanh(B(cn)).get(0);
    }
  }
}

template <class A>
void gru_cell(const float* gi, const float* gh, size_t rows, size_t H, float* h) {
  using B = typename Simd<A>::B;
  constexpr size_t W = Simd<A>::W;
  for (size_t r = 0; r < rows; ++r) {
    const float* a = gi + r * 3 * H;
    const float* b = gh + r * 3 * H;
    float* hr = h + r * H;
    size_t j = 0;
    for (; j + W <= H; j += W) {
      const B reset = sigmoid<A>(B::load_unaligned(a + j) + B::load_unaligned(b + j));
      const B update = sigmoid<A>(B::load_unaligned(a + H + j) + B::load_unaligned(b + H + j));
      const B cand = xsimd::tanh(B::load_unaligned(a + 2 * H + j) + reset * B::load_unaligned(b + 2 * H + j));
      const B hv = B::load_unaligned(hr + j);
      ((B(1.f) - update) * cand + update * hv).store_unaligned(hr + j);
    }
    for (; j < H; ++j) {
      auto sg = [](float v) { return 1.f / (1.f + xsimd::exp(B(-v)).get(0)); };
      const float reset = sg(a[j] + b[j]), update = sg(a[H + j] + b[H + j]);
      const float cand = xsimd::tanh(B(a[2 * H + j] + reset * b[2 * H + j])).get(0);
      hr[j] = (1.f - update) * cand + update * hr[j];
    }
  }
}

template <class A, size_t NV, size_t MR>
KernelTable make_table(const char* name, const KernelTable& scalar) {
  KernelTable t = scalar;  // conv2d and the unpacked linear stay scalar
  t.name = name;
  t.packed_floats = &Packing<A, NV>::packed_floats;
  t.pack_linear = &Packing<A, NV>::pack;
  t.linear_packed = &linear_packed<A, NV, MR>;
  t.lstm_cell = &lstm_cell<A>;
  t.gru_cell = &gru_cell<A>;
  t.relu = &relu<A>;
  t.leaky_relu = &leaky_relu<A>;
  t.tanh = &tanh_inplace<A>;
  return t;
}

}  // namespace
}  // namespace trajrt::kernels
