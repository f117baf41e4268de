// Scalar reference kernels: the plain versions every optimized path is compared to.
#include <algorithm>
#include <cmath>

#include "trajrt/kernels/kernel_table.h"

#include "bf16_scalar.h"

namespace trajrt::kernels {
namespace {

void linear(const float* x, size_t ldx, size_t rows, size_t in, const float* W, const float* bias, size_t out, float* y,
            size_t ldy, bool accumulate) {
  for (size_t r = 0; r < rows; ++r) {
    const float* xr = x + r * ldx;
    float* yr = y + r * ldy;
    for (size_t o = 0; o < out; ++o) {
      const float* w = W + o * in;
      float acc = 0.f;
      for (size_t i = 0; i < in; ++i) acc += w[i] * xr[i];
      if (bias) acc += bias[o];
      yr[o] = accumulate ? yr[o] + acc : acc;
    }
  }
}

inline float sigmoid(float v) { return 1.f / (1.f + std::exp(-v)); }

void lstm_cell(const float* gates, size_t rows, size_t hidden, const unsigned char* active, float* h, float* c) {
  for (size_t r = 0; r < rows; ++r) {
    if (active && !active[r]) continue;
    const float* g = gates + r * 4 * hidden;
    float* hr = h + r * hidden;
    float* cr = c + r * hidden;
    for (size_t j = 0; j < hidden; ++j) {
      const float i_gate = sigmoid(g[j]);
      const float f_gate = sigmoid(g[hidden + j]);
      const float g_gate = std::tanh(g[2 * hidden + j]);
      const float o_gate = sigmoid(g[3 * hidden + j]);
      cr[j] = f_gate * cr[j] + i_gate * g_gate;
      hr[j] = o_gate * std::tanh(cr[j]);
    }
  }
}

void gru_cell(const float* gi, const float* gh, size_t rows, size_t hidden, float* h) {
  for (size_t r = 0; r < rows; ++r) {
    const float* a = gi + r * 3 * hidden;
    const float* b = gh + r * 3 * hidden;
    float* hr = h + r * hidden;
    for (size_t j = 0; j < hidden; ++j) {
      const float reset = sigmoid(a[j] + b[j]);
      const float update = sigmoid(a[hidden + j] + b[hidden + j]);
      const float cand = std::tanh(a[2 * hidden + j] + reset * b[2 * hidden + j]);
      hr[j] = (1.f - update) * cand + update * hr[j];
    }
  }
}

void gru_cell_hoisted(const float* base, const float* a, size_t na, const float* Wa, const float* gh, size_t rows,
                      size_t hidden, const float* h_prev, float* h) {
  const size_t H3 = 3 * hidden;
  float gi[3 * kMaxHoistedGruHidden];  // callers keep hidden within it (GraphExecutor checks at load)
  for (size_t r = 0; r < rows; ++r) {
    for (size_t j = 0; j < H3; ++j) {
      float sum = 0.f;
      for (size_t s = 0; s < na; ++s) sum += a[r * na + s] * Wa[s * H3 + j];
      gi[j] = base[r * H3 + j] + sum;
    }
    if (h_prev != h) std::copy(h_prev + r * hidden, h_prev + (r + 1) * hidden, h + r * hidden);
    gru_cell(gi, gh + r * H3, 1, hidden, h + r * hidden);
  }
}

void relu(float* x, size_t n) {
  for (size_t i = 0; i < n; ++i) x[i] = x[i] > 0.f ? x[i] : 0.f;
}

void leaky_relu(float* x, size_t n, float slope) {
  for (size_t i = 0; i < n; ++i) x[i] = x[i] >= 0.f ? x[i] : x[i] * slope;
}

void tanh_inplace(float* x, size_t n) {
  for (size_t i = 0; i < n; ++i) x[i] = std::tanh(x[i]);
}

void conv2d(const float* x, size_t cin, size_t h, size_t w, const float* W, const float* bias, size_t cout, size_t kh,
            size_t kw, size_t sh, size_t sw, float* y) {
  const size_t ho = (h - kh) / sh + 1, wo = (w - kw) / sw + 1;
  for (size_t co = 0; co < cout; ++co) {
    for (size_t oy = 0; oy < ho; ++oy) {
      for (size_t ox = 0; ox < wo; ++ox) {
        float acc = bias ? bias[co] : 0.f;
        for (size_t ci = 0; ci < cin; ++ci) {
          const float* wk = W + ((co * cin + ci) * kh) * kw;
          const float* xc = x + (ci * h + oy * sh) * w + ox * sw;
          for (size_t ky = 0; ky < kh; ++ky)
            for (size_t kx = 0; kx < kw; ++kx) acc += wk[ky * kw + kx] * xc[ky * w + kx];
        }
        y[(co * ho + oy) * wo + ox] = acc;
      }
    }
  }
}

// The scalar path keeps PyTorch's [out, in] layout as its "packed" form.
size_t packed_floats(size_t out, size_t in) { return out * in; }
void pack_linear(const float* W, size_t out, size_t in, float* dst) { std::copy(W, W + out * in, dst); }
void linear_packed(const float* x, size_t ldx, size_t rows, size_t in, const float* packed, const float* bias,
                   size_t out, float* y, size_t ldy, bool accumulate) {
  linear(x, ldx, rows, in, packed, bias, out, y, ldy, accumulate);
}

// The FMA probe's scalar twin: the same chains, one float each (a multiply and an add).
uint64_t fma_probe(size_t rounds, float* sink) {
  float acc[kFmaProbeChains];
  for (size_t c = 0; c < kFmaProbeChains; ++c) acc[c] = *sink + 1e-3f * static_cast<float>(c);
  for (size_t r = 0; r < rounds; ++r)
    for (size_t c = 0; c < kFmaProbeChains; ++c) acc[c] = acc[c] * 0.999f + 1e-3f;
  float sum = 0.f;
  for (float v : acc) sum += v;
  *sink = sum;
  return 2 * kFmaProbeChains * rounds;
}

}  // namespace

const KernelTable& scalar_kernels() {
  static const KernelTable table{"scalar",
                                 linear,
                                 packed_floats,
                                 pack_linear,
                                 linear_packed,
                                 lstm_cell,
                                 gru_cell,
                                 gru_cell_hoisted,
                                 relu,
                                 leaky_relu,
                                 tanh_inplace,
                                 conv2d,
                                 bf16_scalar::packed_words,
                                 bf16_scalar::pack,
                                 bf16_scalar::linear,
                                 fma_probe};
  return table;
}

}  // namespace trajrt::kernels
