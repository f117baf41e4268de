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
#include <type_traits>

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

// Loads and stores of n <= W lanes (the tail of a hidden vector) through a buffer.
template <class A>
inline typename Simd<A>::B load_part(const float* p, size_t n) {
  using B = typename Simd<A>::B;
  if (n == B::size) return B::load_unaligned(p);
  alignas(64) float tmp[B::size] = {};
  std::memcpy(tmp, p, n * sizeof(float));
  return B::load_aligned(tmp);
}

template <class A>
inline void store_part(const typename Simd<A>::B& v, float* p, size_t n) {
  using B = typename Simd<A>::B;
  if (n == B::size) return v.store_unaligned(p);
  alignas(64) float tmp[B::size];
  v.store_aligned(tmp);
  std::memcpy(p, tmp, n * sizeof(float));
}

// Panels of NV vectors of output columns; NV follows the matrix width so a narrow
// output is not padded to the widest panel. pack() and the kernel derive the layout from
// `out` the same way, so callers never see it. At most W/2 outputs (the fused GMM heads: 6
// columns) would leave most of a panel's lanes idle: those matrices are stored row by row
// instead, each row zero-padded to whole vectors (the dot layout, linear_dot).
template <class A, size_t NVMAX>
struct Packing {
  static constexpr size_t W = Simd<A>::W;
  static constexpr size_t kMaxDotOut = W / 2;
  static bool dot(size_t out) { return out <= kMaxDotOut; }
  static size_t padded_in(size_t in) { return (in + W - 1) / W * W; }
  static size_t nv(size_t out) { return Simd<A>::min_sz(NVMAX, (out + W - 1) / W < 1 ? 1 : (out + W - 1) / W); }
  static size_t nr(size_t out) { return nv(out) * W; }
  static size_t panels(size_t out) { return (out + nr(out) - 1) / nr(out); }
  static size_t packed_floats(size_t out, size_t in) {
    return dot(out) ? out * padded_in(in) : panels(out) * in * nr(out);
  }

  static void pack(const float* Wt, size_t out, size_t in, float* dst) {
    if (dot(out)) {
      const size_t ip = padded_in(in);
      for (size_t o = 0; o < out; ++o)
        for (size_t i = 0; i < ip; ++i) dst[o * ip + i] = i < in ? Wt[o * in + i] : 0.f;
      return;
    }
    const size_t NR = nr(out);
    for (size_t p = 0; p < panels(out); ++p)
      for (size_t i = 0; i < in; ++i)
        for (size_t c = 0; c < NR; ++c) {
          const size_t o = p * NR + c;
          dst[(p * in + i) * NR + c] = o < out ? Wt[o * in + i] : 0.f;
        }
  }
};

// The dot layout's product (OUT <= W/2 outputs): two rows at a time, each output a vector
// of partial sums along `in` (the x vector loaded once for all outputs, each weight vector
// once for both rows), then one sum_lanes for the 2 x OUT sums: row 0's in lanes [0, OUT),
// row 1's in [W/2, W/2 + OUT). A panel would spend a whole vector per row and k on OUT
// columns.
// The lane sums of W vectors as one vector: lane i = the sum of v[i]'s lanes. A transpose
// tree of shuffles and adds in registers: 15 adds for 16 vectors (AVX-512), 7 for 8 (AVX2).
// (xsimd 8.1's haddp permutes the lanes on AVX-512, and goes through memory.) Each level
// pairs vectors and leaves the lanes in a fixed order; the input is read in the inverse
// order (kIn, an involution) so that the output lanes come out in order.
template <class A>
inline typename Simd<A>::B sum_lanes(const typename Simd<A>::B* v) {
  using B = typename Simd<A>::B;
  if constexpr (Simd<A>::W == 16) {
    constexpr size_t kIn[16] = {0, 2, 1, 3, 8, 10, 9, 11, 4, 6, 5, 7, 12, 14, 13, 15};
    __m512 u[8], w[4], x[2];
    for (size_t i = 0; i < 8; ++i) {  // 128-bit blocks: v_i's halves folded, then v_{i+8}'s
      const __m512 a = v[kIn[i]], b = v[kIn[i + 8]];
      u[i] = _mm512_add_ps(_mm512_shuffle_f32x4(a, b, 0x44), _mm512_shuffle_f32x4(a, b, 0xEE));
    }
    for (size_t i = 0; i < 4; ++i)
      w[i] = _mm512_add_ps(_mm512_shuffle_f32x4(u[i], u[i + 4], 0x88), _mm512_shuffle_f32x4(u[i], u[i + 4], 0xDD));
    for (size_t i = 0; i < 2; ++i)
      x[i] = _mm512_add_ps(_mm512_shuffle_ps(w[i], w[i + 2], 0x44), _mm512_shuffle_ps(w[i], w[i + 2], 0xEE));
    return B(_mm512_add_ps(_mm512_shuffle_ps(x[0], x[1], 0x88), _mm512_shuffle_ps(x[0], x[1], 0xDD)));
  } else {
    static_assert(Simd<A>::W == 8, "sum_lanes: AVX-512 or AVX2");
    constexpr size_t kIn[8] = {0, 2, 1, 3, 4, 6, 5, 7};
    __m256 u[4], x[2];
    for (size_t i = 0; i < 4; ++i) {
      const __m256 a = v[kIn[i]], b = v[kIn[i + 4]];
      u[i] = _mm256_add_ps(_mm256_permute2f128_ps(a, b, 0x20), _mm256_permute2f128_ps(a, b, 0x31));
    }
    for (size_t i = 0; i < 2; ++i)
      x[i] = _mm256_add_ps(_mm256_shuffle_ps(u[i], u[i + 2], 0x44), _mm256_shuffle_ps(u[i], u[i + 2], 0xEE));
    return B(_mm256_add_ps(_mm256_shuffle_ps(x[0], x[1], 0x88), _mm256_shuffle_ps(x[0], x[1], 0xDD)));
  }
}

template <class A, size_t OUT>
void linear_dot(const float* x, size_t ldx, size_t rows, size_t in, const float* packed, const float* bias, float* y,
                size_t ldy, bool accumulate) {
  using B = typename Simd<A>::B;
  constexpr size_t W = Simd<A>::W, HALF = W / 2;
  static_assert(OUT >= 1 && OUT <= HALF, "the dot layout holds at most W/2 outputs");
  const size_t ip = Packing<A, 1>::padded_in(in), full = in / W * W;
  for (size_t r = 0; r < rows; r += 2) {
    const size_t nr = Simd<A>::min_sz(2, rows - r);
    B acc[W];
    for (size_t i = 0; i < W; ++i) acc[i] = B(0.f);
    auto step = [&](size_t k, size_t n) {
      for (size_t m = 0; m < nr; ++m) {
        const B xv = load_part<A>(x + (r + m) * ldx + k, n);
        for (size_t o = 0; o < OUT; ++o)
          acc[m * HALF + o] = xsimd::fma(xv, B::load_unaligned(packed + o * ip + k), acc[m * HALF + o]);
      }
    };
    for (size_t k = 0; k < full; k += W) step(k, W);
    if (full < in) step(full, in - full);
    alignas(64) float sums[W];
    sum_lanes<A>(acc).store_aligned(sums);
    for (size_t m = 0; m < nr; ++m) {
      float* yr = y + (r + m) * ldy;
      for (size_t o = 0; o < OUT; ++o) {
        const float v = sums[m * HALF + o] + (bias ? bias[o] : 0.f);
        yr[o] = accumulate ? yr[o] + v : v;
      }
    }
  }
}

// linear_dot for a run-time `out` <= W/2.
template <class A, size_t OUT = Simd<A>::W / 2>
void linear_dot_out(const float* x, size_t ldx, size_t rows, size_t in, const float* packed, const float* bias,
                    size_t out, float* y, size_t ldy, bool accumulate) {
  if constexpr (OUT > 1)
    if (out < OUT) return linear_dot_out<A, OUT - 1>(x, ldx, rows, in, packed, bias, out, y, ldy, accumulate);
  linear_dot<A, OUT>(x, ldx, rows, in, packed, bias, y, ldy, accumulate);
}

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

// Rows left after the full MR blocks (fewer than MR, at most 7).
template <class A, size_t NV>
inline void micro_kernel_tail(size_t n, const float* x, size_t ldx, size_t in, const float* panel, const float* b,
                              size_t cols, float* y, size_t ldy, bool accumulate) {
  switch (n) {
    case 0: break;
    case 1: micro_kernel<A, NV, 1>(x, ldx, in, panel, b, cols, y, ldy, accumulate); break;
    case 2: micro_kernel<A, NV, 2>(x, ldx, in, panel, b, cols, y, ldy, accumulate); break;
    case 3: micro_kernel<A, NV, 3>(x, ldx, in, panel, b, cols, y, ldy, accumulate); break;
    case 4: micro_kernel<A, NV, 4>(x, ldx, in, panel, b, cols, y, ldy, accumulate); break;
    case 5: micro_kernel<A, NV, 5>(x, ldx, in, panel, b, cols, y, ldy, accumulate); break;
    case 6: micro_kernel<A, NV, 6>(x, ldx, in, panel, b, cols, y, ldy, accumulate); break;
    default: micro_kernel<A, NV, 7>(x, ldx, in, panel, b, cols, y, ldy, accumulate); break;
  }
}

// The row blocks of a panel: MR rows each, and the rows left over. A block of 1-3 rows has
// too few accumulators to hide the multiply-add latency (a 3-row block cost twice a 6-row
// block's time per row, a 2-row one 1.5 times), so with MR = 6 a remainder of 1-3 rows is
// folded into the blocks before it: 8 rows as 4 + 4, 9 as 5 + 4, 13 as 5 + 4 + 4.
// Returns the number of leading rows done as MR-row blocks; `last` gets the sizes of the
// blocks after them (0-terminated, at most 3).
template <size_t MR>
inline size_t row_blocks(size_t rows, size_t (&last)[4]) {
  last[0] = last[1] = last[2] = last[3] = 0;
  const size_t q = rows % MR;
  size_t whole = rows - q;
  if constexpr (MR == 6) {
    if (q == 2 && whole >= 6) return last[0] = 4, last[1] = 4, whole - 6;
    if (q == 3 && whole >= 6) return last[0] = 5, last[1] = 4, whole - 6;
    if (q == 1 && whole >= 12) return last[0] = 5, last[1] = 4, last[2] = 4, whole - 12;
  }
  last[0] = q;
  return whole;
}

template <class A, size_t NV, size_t MR>
void linear_panels(const float* x, size_t ldx, size_t rows, size_t in, const float* packed, const float* bias,
                   size_t out, float* y, size_t ldy, bool accumulate) {
  static_assert(MR <= 8, "the row tail handles at most 7 rows");
  constexpr size_t NR = NV * Simd<A>::W;
  const size_t panels = (out + NR - 1) / NR;
  size_t last[4];
  const size_t whole = row_blocks<MR>(rows, last);
  for (size_t p = 0; p < panels; ++p) {
    const float* panel = packed + p * in * NR;
    const size_t c0 = p * NR;
    const size_t cols = Simd<A>::min_sz(NR, out - c0);
    const float* b = bias ? bias + c0 : nullptr;
    size_t r = 0;
    for (; r < whole; r += MR)
      micro_kernel<A, NV, MR>(x + r * ldx, ldx, in, panel, b, cols, y + r * ldy + c0, ldy, accumulate);
    for (size_t i = 0; last[i] != 0; r += last[i++])
      micro_kernel_tail<A, NV>(last[i], x + r * ldx, ldx, in, panel, b, cols, y + r * ldy + c0, ldy, accumulate);
  }
}

// NVMAX x MR is the widest register block (MR rows); narrower panels hold fewer
// accumulators per row, so they take 8 rows at a time.
template <class A, size_t NVMAX, size_t MR>
void linear_packed(const float* x, size_t ldx, size_t rows, size_t in, const float* packed, const float* bias,
                   size_t out, float* y, size_t ldy, bool accumulate) {
  if (Packing<A, NVMAX>::dot(out)) return linear_dot_out<A>(x, ldx, rows, in, packed, bias, out, y, ldy, accumulate);
  switch (Packing<A, NVMAX>::nv(out)) {
    case 1: linear_panels<A, 1, (NVMAX == 1 ? MR : 8)>(x, ldx, rows, in, packed, bias, out, y, ldy, accumulate); break;
    case 2:
      if constexpr (NVMAX >= 2) linear_panels<A, 2, (NVMAX == 2 ? MR : 8)>(x, ldx, rows, in, packed, bias, out, y, ldy, accumulate);
      break;
    case 3:
      if constexpr (NVMAX >= 3) linear_panels<A, 3, (NVMAX == 3 ? MR : 8)>(x, ldx, rows, in, packed, bias, out, y, ldy, accumulate);
      break;
    default:
      if constexpr (NVMAX >= 4) linear_panels<A, NVMAX, MR>(x, ldx, rows, in, packed, bias, out, y, ldy, accumulate);
      break;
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

// tanh and sigmoid through one exponential, 2^y in lockstep over U vectors (exp2_n):
//   sigmoid(v) = 1 / (1 + 2^(-v log2 e)),  tanh(v) = 1 - 2 / (1 + 2^(2 v log2 e)).
// 2^y = 2^n 2^f with n = floor(y) and f = y - n in [0, 1] (exact), 2^f by a degree-5
// polynomial (a near-minimax fit in relative error on [0, 1], 1.6e-7 with these float
// coefficients), and 2^n applied exactly.
// - AVX-512: f by vreduceps (y minus y rounded down, one instruction) and 2^n by vscalefps,
//   which scales by 2^floor(y) itself and saturates: y = +inf or beyond 127 gives inf, y = -inf
//   or below -149 gives 0, so the functions reach their limits 0, 1, -1 exactly, with no clamp.
//   NaN stays NaN.
// - The other paths build 2^n from the exponent bits, so y is clamped to +-126 first (2^n a
//   normal float). The clamp is min(c, y), max(-c, .) so that a NaN stays NaN (x86 min/max
//   return the second operand on NaN). The two agree for |y| <= 126; beyond it both
//   functions are 0, 1 or -1 to within 1e-38.
//
// Both are accurate in absolute error (sigmoid about 1e-7, tanh about 2e-7), which is what
// the cells need: tanh's relative error near 0 is not kept small (tanh(1e-30) is 0). Per
// vector on AVX-512 this is 8 operations on the FMA pipes and a division (11 with the clamp
// and the separate rounding; 11 and a division for the rational function the cells used
// before, Eigen's float minimax tanh x P(x^2) / Q(x^2), which also needed a small-x select).
constexpr float kExp2Clamp = 126.f;
constexpr float kExp2Poly[6] = {0.9999999403953552f,  0.6931530833244324f,   0.24015361070632935f,
                                0.05582631751894951f, 0.008989340625703335f, 0.001877576345577836f};
constexpr float kLog2e = 1.4426950408889634f;

// c[N-1] t^(N-1) + ... + c[0] by Horner's rule, for U independent vectors in lockstep
// (each step written for all U before the next): the scheduler always has U ready multiply-adds
// instead of one chain's (the cells' activations are latency chains with a division).
template <class A, size_t U, size_t N>
inline void horner_n(const typename Simd<A>::B (&t)[U], const float (&c)[N], typename Simd<A>::B (&acc)[U]) {
  using B = typename Simd<A>::B;
  for (size_t u = 0; u < U; ++u) acc[u] = xsimd::fma(t[u], B(c[N - 1]), B(c[N - 2]));
  for (size_t k = N - 2; k-- > 0;)
    for (size_t u = 0; u < U; ++u) acc[u] = xsimd::fma(t[u], acc[u], B(c[k]));
}

// v = 2^(scale * v) for U vectors.
template <class A, size_t U>
inline void exp2_n(typename Simd<A>::B (&v)[U], float scale) {
  using B = typename Simd<A>::B;
  B f[U], p[U];
  if constexpr (std::is_base_of<xsimd::avx512f, A>::value) {
    for (size_t u = 0; u < U; ++u) v[u] = v[u] * B(scale);
    for (size_t u = 0; u < U; ++u) f[u] = _mm512_reduce_ps(v[u], _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
    horner_n<A, U>(f, kExp2Poly, p);
    for (size_t u = 0; u < U; ++u) v[u] = _mm512_scalef_ps(p[u], v[u]);
  } else {
    using I = xsimd::batch<int32_t, A>;
    B n[U];
    for (size_t u = 0; u < U; ++u) v[u] = xsimd::max(B(-kExp2Clamp), xsimd::min(B(kExp2Clamp), v[u] * B(scale)));
    for (size_t u = 0; u < U; ++u) n[u] = xsimd::floor(v[u]);
    for (size_t u = 0; u < U; ++u) f[u] = v[u] - n[u];
    horner_n<A, U>(f, kExp2Poly, p);
    for (size_t u = 0; u < U; ++u) v[u] = p[u] * xsimd::bitwise_cast<B>((xsimd::to_int(n[u]) + I(127)) << 23);
  }
}

// With `store_to`, each result is also stored (aligned) to store_to + u * W as soon as it is
// formed: stored from a loop of its own, GCC turned the update gate's stores into a memcpy
// through the stack (4 more stores and 4 loads per 4 vectors).
template <class A, size_t U>
inline void sigmoid_n(typename Simd<A>::B (&v)[U], float* store_to = nullptr) {
  using B = typename Simd<A>::B;
  exp2_n<A, U>(v, -kLog2e);
  for (size_t u = 0; u < U; ++u) {
    v[u] = B(1.f) / (B(1.f) + v[u]);
    if (store_to) v[u].store_aligned(store_to + u * Simd<A>::W);
  }
}

template <class A, size_t U>
inline void tanh_n(typename Simd<A>::B (&v)[U]) {
  using B = typename Simd<A>::B;
  exp2_n<A, U>(v, 2 * kLog2e);
  for (size_t u = 0; u < U; ++u) v[u] = B(1.f) - B(2.f) / (B(1.f) + v[u]);
}

template <class A>
inline typename Simd<A>::B fast_tanh(const typename Simd<A>::B& v) {
  typename Simd<A>::B one[1] = {v};
  tanh_n<A, 1>(one);
  return one[0];
}

template <class A>
inline typename Simd<A>::B sigmoid(const typename Simd<A>::B& v) {
  typename Simd<A>::B one[1] = {v};
  sigmoid_n<A, 1>(one);
  return one[0];
}

template <class A>
void tanh_inplace(float* x, size_t n) {
  map_inplace<A>(x, n, [](const typename Simd<A>::B& v) { return fast_tanh<A>(v); });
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
    for (size_t j = 0; j < H; j += W) {
      const size_t n = Simd<A>::min_sz(W, H - j);
      const B i_g = sigmoid<A>(load_part<A>(g + j, n));
      const B f_g = sigmoid<A>(load_part<A>(g + H + j, n));
      const B g_g = fast_tanh<A>(load_part<A>(g + 2 * H + j, n));
      const B o_g = sigmoid<A>(load_part<A>(g + 3 * H + j, n));
      const B cn = f_g * load_part<A>(cr + j, n) + i_g * g_g;
      store_part<A>(cn, cr + j, n);
      store_part<A>(o_g * fast_tanh<A>(cn), hr + j, n);
    }
  }
}

// One GRU row in two passes over a block of its hidden vectors, each pass a loop whose
// iterations are independent, so that the out-of-order core overlaps several vectors'
// activations (each a long dependent chain with a division; computed one vector
// after the other the cell ran at about half the FMA rate): first the reset and update
// gates and the candidate's pre-activation gi_n + r * gh_n, kept in block buffers, then
// the candidate and h = (1 - z) n + z h_prev (h_prev may be h). `gi(gate, j, n)` gives the
// input gates' pre-activations of columns gate * H + [j, j + n). Blocks of kGruBlock
// columns: any H.
constexpr size_t kGruBlock = 256;

template <class A, class GateInput>
inline void gru_row(GateInput gi, const float* gh, size_t H, const float* h_prev, float* h) {
  using B = typename Simd<A>::B;
  constexpr size_t W = Simd<A>::W;
  static_assert(kGruBlock % W == 0, "whole vectors per block");
  alignas(64) float cand_in[kGruBlock], update[kGruBlock];
  // `count` (a std::integral_constant) vectors from column j, in lockstep through the
  // activations; the last has n_last lanes (W but for a row's tail).
  auto gates = [&](auto count, size_t j, size_t n_last, float* u, float* c) {
    constexpr size_t K = decltype(count)::value;
    auto lanes = [&](size_t k) { return k + 1 == K ? n_last : W; };
    B reset[K], upd[K];
    for (size_t k = 0; k < K; ++k) reset[k] = gi(0, j + k * W, lanes(k)) + load_part<A>(gh + j + k * W, lanes(k));
    for (size_t k = 0; k < K; ++k) upd[k] = gi(1, j + k * W, lanes(k)) + load_part<A>(gh + H + j + k * W, lanes(k));
    sigmoid_n<A, K>(reset);
    sigmoid_n<A, K>(upd, u);
    for (size_t k = 0; k < K; ++k)
      (gi(2, j + k * W, lanes(k)) + reset[k] * load_part<A>(gh + 2 * H + j + k * W, lanes(k)))
          .store_aligned(c + k * W);
  };
  auto output = [&](auto count, size_t j, size_t n_last, const float* u, const float* c) {
    constexpr size_t K = decltype(count)::value;
    auto lanes = [&](size_t k) { return k + 1 == K ? n_last : W; };
    B cand[K];
    for (size_t k = 0; k < K; ++k) cand[k] = B::load_aligned(c + k * W);
    tanh_n<A, K>(cand);
    for (size_t k = 0; k < K; ++k) {
      const B z = B::load_aligned(u + k * W);
      // (1 - z) n + z h_prev, as n + z (h_prev - n): one multiply fewer.
      store_part<A>(xsimd::fma(z, load_part<A>(h_prev + j + k * W, lanes(k)) - cand[k], cand[k]), h + j + k * W,
                    lanes(k));
    }
  };
  using Four = std::integral_constant<size_t, 4>;
  using One = std::integral_constant<size_t, 1>;
  constexpr size_t kGroup = Four::value * W;
  for (size_t j0 = 0; j0 < H; j0 += kGruBlock) {
    const size_t end = Simd<A>::min_sz(H, j0 + kGruBlock), full = j0 + (end - j0) / W * W;
    const size_t groups = j0 + (end - j0) / kGroup * kGroup;
    // Groups of four full vectors, then full vectors one by one, then the tail; n = W is
    // known at compile time in the first two (direct loads).
    for (size_t j = j0; j < groups; j += kGroup) gates(Four{}, j, W, update + (j - j0), cand_in + (j - j0));
    for (size_t j = groups; j < full; j += W) gates(One{}, j, W, update + (j - j0), cand_in + (j - j0));
    if (full < end) gates(One{}, full, end - full, update + (full - j0), cand_in + (full - j0));
    for (size_t j = j0; j < groups; j += kGroup) output(Four{}, j, W, update + (j - j0), cand_in + (j - j0));
    for (size_t j = groups; j < full; j += W) output(One{}, j, W, update + (j - j0), cand_in + (j - j0));
    if (full < end) output(One{}, full, end - full, update + (full - j0), cand_in + (full - j0));
  }
}

template <class A>
void gru_cell(const float* gi, const float* gh, size_t rows, size_t H, float* h) {
  for (size_t r = 0; r < rows; ++r) {
    const float* a = gi + r * 3 * H;
    auto input = [a, H](size_t gate, size_t j, size_t n) { return load_part<A>(a + gate * H + j, n); };
    gru_row<A>(input, gh + r * 3 * H, H, h + r * H, h + r * H);
  }
}

// gi = base + sum_s a[s] * Wa[s] formed in registers (the rounding of linear_packed
// accumulating onto base: products summed first, then added), then the GRU row. NA > 0:
// the number of varying inputs known at compile time (the fed-back action has 2), so
// its broadcasts stay in registers over the row; NA = 0: `na` of them, read per vector.
template <class A, size_t NA>
void gru_rows_hoisted(const float* base, const float* act, size_t na, const float* Wa, const float* gh, size_t rows,
                      size_t H, const float* h_prev, float* h) {
  using B = typename Simd<A>::B;
  const size_t H3 = 3 * H, n_in = NA ? NA : na;
  for (size_t r = 0; r < rows; ++r) {
    const float* g0 = base + r * H3;
    const float* ar = act + r * n_in;
    B a[NA ? NA : 1];
    for (size_t s = 0; s < NA; ++s) a[s] = B(ar[s]);
    auto input = [&](size_t gate, size_t j, size_t n) {
      const size_t col = gate * H + j;
      auto weight = [&](size_t s) { return load_part<A>(Wa + s * H3 + col, n); };
      B sum = (NA ? a[0] : B(ar[0])) * weight(0);
      for (size_t s = 1; s < n_in; ++s) sum = xsimd::fma(NA ? a[s] : B(ar[s]), weight(s), sum);
      return sum + load_part<A>(g0 + col, n);
    };
    gru_row<A>(input, gh + r * H3, H, h_prev + r * H, h + r * H);
  }
}

template <class A>
void gru_cell_hoisted(const float* base, const float* act, size_t na, const float* Wa, const float* gh, size_t rows,
                      size_t H, const float* h_prev, float* h) {
  switch (na) {
    case 1: return gru_rows_hoisted<A, 1>(base, act, na, Wa, gh, rows, H, h_prev, h);
    case 2: return gru_rows_hoisted<A, 2>(base, act, na, Wa, gh, rows, H, h_prev, h);
    case 3: return gru_rows_hoisted<A, 3>(base, act, na, Wa, gh, rows, H, h_prev, h);
    default: return gru_rows_hoisted<A, 0>(base, act, na, Wa, gh, rows, H, h_prev, h);
  }
}

// kFmaProbeChains vectors updated acc = acc * m + a, chain by chain, round after round:
// each multiply-add waits only for its own chain's previous one. The chains start from
// *sink, a value the compiler cannot know (constant starts it folds: 1 * m + a rounds back
// to 1 for m close to 1), and converge to a / (1 - m) = 1, far from denormals.
template <class A>
uint64_t fma_probe(size_t rounds, float* sink) {
  using B = typename Simd<A>::B;
  B acc[kFmaProbeChains];
  for (size_t c = 0; c < kFmaProbeChains; ++c) acc[c] = B(*sink + 1e-3f * static_cast<float>(c));
  const B m(0.999f), a(1e-3f);
  for (size_t r = 0; r < rounds; ++r)
#pragma GCC unroll 16
    for (size_t c = 0; c < kFmaProbeChains; ++c) acc[c] = xsimd::fma(acc[c], m, a);
  B sum = acc[0];
  for (size_t c = 1; c < kFmaProbeChains; ++c) sum += acc[c];
  alignas(64) float lanes[Simd<A>::W];
  sum.store_aligned(lanes);
  *sink = 0.f;
  for (float v : lanes) *sink += v;
  return 2 * Simd<A>::W * kFmaProbeChains * rounds;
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
  t.gru_cell_hoisted = &gru_cell_hoisted<A>;
  t.relu = &relu<A>;
  t.leaky_relu = &leaky_relu<A>;
  t.tanh = &tanh_inplace<A>;
  t.fma_probe = &fma_probe<A>;
  // The bf16 product is the scalar emulation there; a SIMD path has its own or none.
  t.packed_bf16_words = nullptr;
  t.pack_linear_bf16 = nullptr;
  t.linear_packed_bf16 = nullptr;
  return t;
}

}  // namespace
}  // namespace trajrt::kernels
