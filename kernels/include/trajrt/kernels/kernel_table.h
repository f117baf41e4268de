// KernelTable: the numeric kernels every graph op and the decoder rollout use.
//
// Kernels are pure functions on caller-owned float arrays: no allocation, no
// state, no knowledge of models or scenes. One table per instruction-set path
// is filled once; the runtime picks one at load (scalar_kernels() is the
// portable reference every faster path is tested against).
//
// Layout conventions: row-major; a batch of `rows` vectors is stored with a
// leading dimension (`ld*`, in floats) so kernels can read and write slices of
// wider arrays (e.g. a column block of a concatenation) in place.
#pragma once

#include <cstddef>
#include <cstdint>

namespace trajrt::kernels {

// Largest reduction (in) linear_packed_bf16 takes (it rounds a block of x rows on the stack).
constexpr size_t kMaxBf16Inner = 1024;

// Independent multiply-add chains fma_probe keeps in registers: enough to fill two FMA
// pipes of latency 4 with some slack, few enough for AVX2's 16 registers with its constants.
constexpr size_t kFmaProbeChains = 10;

// Largest hidden size gru_cell_hoisted takes (the scalar path keeps one row of gi on the stack).
constexpr size_t kMaxHoistedGruHidden = 1024;

struct KernelTable {
  const char* name;

  // y[r, o] = bias[o] + sum_i W[o, i] * x[r, i]   (W is [out, in], PyTorch layout;
  // bias may be null). Accumulates onto y instead when `accumulate` is true.
  void (*linear)(const float* x, size_t ldx, size_t rows, size_t in, const float* W, const float* bias, size_t out,
                 float* y, size_t ldy, bool accumulate);

  // The same product with W pre-packed once (at load) into this path's layout:
  // packed_floats(out, in) floats, filled by pack_linear(W, out, in, dst). The layout
  // may depend on `out` (narrow matrices get narrow panels), never on the rows.
  size_t (*packed_floats)(size_t out, size_t in);
  void (*pack_linear)(const float* W, size_t out, size_t in, float* dst);
  void (*linear_packed)(const float* x, size_t ldx, size_t rows, size_t in, const float* packed, const float* bias,
                        size_t out, float* y, size_t ldy, bool accumulate);

  // LSTM cell update from pre-activations g[r, 4H] (gate order i, f, g, o as PyTorch):
  // c = sigmoid(f) * c + sigmoid(i) * tanh(g);  h = sigmoid(o) * tanh(c). Rows with
  // active[r] == 0 are left unchanged (variable-length sequences); active may be null.
  void (*lstm_cell)(const float* gates, size_t rows, size_t hidden, const unsigned char* active, float* h, float* c);

  // GRU cell update (PyTorch gate order r, z, n): gi = W_ih x + b_ih, gh = W_hh h + b_hh,
  // r = sigmoid(gi_r + gh_r), z = sigmoid(gi_z + gh_z), n = tanh(gi_n + r * gh_n),
  // h = (1 - z) * n + z * h.
  void (*gru_cell)(const float* gi, const float* gh, size_t rows, size_t hidden, float* h);

  // The same cell with gi given as a hoisted part plus a few varying inputs (the
  // decoder's fed-back action): gi[r, :] = base[r, :] + sum_s a[r, s] * Wa[s, :], with
  // base [rows, 3H], a [rows, na], Wa [na, 3H] (the W_ih columns of a, transposed).
  // Saves writing gi to memory and a thin matrix product per step. Reads the previous
  // state from h_prev and writes the new one to h ([rows, H] each; h_prev == h updates in
  // place), so a caller alternating two buffers copies no state between steps.
  void (*gru_cell_hoisted)(const float* base, const float* a, size_t na, const float* Wa, const float* gh, size_t rows,
                           size_t hidden, const float* h_prev, float* h);

  // In-place elementwise activations on n floats.
  void (*relu)(float* x, size_t n);
  void (*leaky_relu)(float* x, size_t n, float negative_slope);
  void (*tanh)(float* x, size_t n);

  // Direct convolution, no padding: x [cin, h, w] -> y [cout, ho, wo], W [cout, cin, kh, kw].
  void (*conv2d)(const float* x, size_t cin, size_t h, size_t w, const float* W, const float* bias, size_t cout,
                 size_t kh, size_t kw, size_t sh, size_t sw, float* y);

  // The opt-in bf16 product (PredictorOptions::precision, the decoder's W_hh h): y as
  // linear_packed, with W rounded to bf16 once by pack_linear_bf16 (packed_bf16_words(out,
  // in) uint16 words) and x rounded to bf16 (bf16.h: bf16_round_input, fp32 denormals as
  // zero) as the product's input only; products
  // summed in fp32, two k at a time as VDPBF16PS does (the odd k first, each sum rounded,
  // bf16 denormals read as zero and fp32 denormal sums flushed), then bias, then y.
  // in <= kMaxBf16Inner. Null on paths without it: the "avx512" path has it only on CPUs
  // with avx512_bf16; "scalar" has the bit-exact emulation (the reference, slow).
  size_t (*packed_bf16_words)(size_t out, size_t in) = nullptr;
  void (*pack_linear_bf16)(const float* W, size_t out, size_t in, uint16_t* dst) = nullptr;
  void (*linear_packed_bf16)(const float* x, size_t ldx, size_t rows, size_t in, const uint16_t* packed,
                             const float* bias, size_t out, float* y, size_t ldy, bool accumulate) = nullptr;

  // The fp32 FMA peak probe (`trajrt bench` measures the floor's peak with it): `rounds`
  // rounds of kFmaProbeChains independent multiply-add chains, one vector each, held in
  // registers (no memory traffic), each starting from *sink (any finite value: the chains
  // converge to 1). Writes a value that depends on every chain to *sink, so nothing is
  // optimized away, and returns the FLOPs done: 2 per lane per multiply-add.
  uint64_t (*fma_probe)(size_t rounds, float* sink) = nullptr;
};

// The portable scalar path (always available).
const KernelTable& scalar_kernels();

// Every path this CPU can run, fastest first (scalar last). The SIMD paths are
// compiled into their own translation units with their own ISA flags and only
// listed when the CPU reports the features (checked once, at first call).
const KernelTable* const* available_kernels(size_t* count);

// The fastest available path, or the one named ("avx512", "avx2", "scalar");
// nullptr when that one is not available here.
const KernelTable* select_kernels(const char* name = nullptr);

}  // namespace trajrt::kernels
