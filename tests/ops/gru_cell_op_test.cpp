// GRUCell on every kernel path against the double reference: plainly, with the
// decoder's step-0 recurrent table, and with the hoisted input (GraphExecutor's
// loop-invariant hoist) both added here and fused into the cell kernel, whose SIMD
// form walks H in chunks of 4 vectors then a tail of single vectors: hidden sizes
// below, at, above and multiples of the chunk and of the vector. On paths with the bf16
// product, the op's bf16 W_hh h (Precision::bf16) against the same reference on the
// bf16-rounded W_hh and h, around that kernel's tiles (k pairs, 16 lanes, 64-column
// panels, 6-row blocks).
#include <gtest/gtest.h>

#include "trajrt/kernels/bf16.h"

#include "op_runner.h"
#include "reference.h"

namespace trajrt::testing {
namespace {

enum class Input { Plain, Recurrent, Hoisted, HoistedFused };

struct Gru {
  size_t rows, in, H;
  std::vector<float> W_ih, W_hh, b_ih, b_hh, x, h;
};

Gru random_gru(std::mt19937& rng, size_t rows, size_t in, size_t H) {
  return {rows,
          in,
          H,
          random_floats(rng, 3 * H * in, 0.4f),
          random_floats(rng, 3 * H * H, 0.4f),
          random_floats(rng, 3 * H),
          random_floats(rng, 3 * H),
          random_floats(rng, rows * in),
          random_floats(rng, rows * H)};
}

std::vector<float> bf16_rounded(std::vector<float> v) {
  for (float& x : v) x = kernels::bf16_to_float(kernels::bf16_round(x));
  return v;
}

// `bf16`: W_hh h on bf16-rounded operands (the products are exact; only the sum rounds).
Doubles gru_ref(const Gru& g, bool bf16 = false) {
  Doubles out;
  const size_t H = g.H;
  const std::vector<float> W_hh = bf16 ? bf16_rounded(g.W_hh) : g.W_hh, h = bf16 ? bf16_rounded(g.h) : g.h;
  for (size_t r = 0; r < g.rows; ++r) {
    const Doubles gi = linear_ref(g.x.data() + r * g.in, g.in, g.W_ih, g.b_ih.data(), 3 * H);
    const Doubles gh = linear_ref(h.data() + r * H, H, W_hh, g.b_hh.data(), 3 * H);
    for (size_t j = 0; j < H; ++j) {
      const double rg = sigmoid(gi[j] + gh[j]), z = sigmoid(gi[H + j] + gh[H + j]);
      const double n = std::tanh(gi[2 * H + j] + rg * gh[2 * H + j]);
      out.push_back((1 - z) * n + z * g.h[r * H + j]);
    }
  }
  return out;
}

// The hoist of x = [invariant (in - na columns), varying (na columns)]: base = W_inv x_inv + b_ih
// and the varying columns of W_ih, packed or transposed ([na][3H]) as the cell kernel reads them.
struct Hoist {
  std::vector<float> base, xa, Wa;
  GruHoistedInput view;
};

void make_hoist(const kernels::KernelTable& k, const Gru& g, size_t na, bool fused, Hoist& ho) {
  const size_t H3 = 3 * g.H, ninv = g.in - na;
  for (size_t r = 0; r < g.rows; ++r) {
    for (size_t o = 0; o < H3; ++o) {
      float acc = g.b_ih[o];
      for (size_t i = 0; i < ninv; ++i) acc += g.W_ih[o * g.in + i] * g.x[r * g.in + i];
      ho.base.push_back(acc);
    }
    for (size_t i = ninv; i < g.in; ++i) ho.xa.push_back(g.x[r * g.in + i]);
  }
  std::vector<float> cols(H3 * na);
  for (size_t o = 0; o < H3; ++o)
    for (size_t i = 0; i < na; ++i) cols[o * na + i] = g.W_ih[o * g.in + ninv + i];
  if (fused) {
    ho.Wa.resize(na * H3);
    for (size_t o = 0; o < H3; ++o)
      for (size_t i = 0; i < na; ++i) ho.Wa[i * H3 + o] = cols[o * na + i];
  } else {
    ho.Wa.resize(k.packed_floats(H3, na));
    k.pack_linear(cols.data(), H3, na, ho.Wa.data());
  }
  ho.view.base = ho.base.data();
  ho.view.fused_cell = fused;
  ho.view.varying = {{ho.xa.data(), na, ho.Wa.data()}};
}

void check_gru(const kernels::KernelTable& k, const Gru& g, Input mode, bool bf16 = false) {
  const size_t H = g.H, in = g.in;
  OpRunner op(OpKind::GRUCell, GruCellAttrs{static_cast<int>(in), static_cast<int>(H)});
  op.add_param({static_cast<int>(3 * H), static_cast<int>(in)}, g.W_ih);
  op.add_param({static_cast<int>(3 * H), static_cast<int>(H)}, g.W_hh);
  op.add_param({static_cast<int>(3 * H)}, g.b_ih);
  op.add_param({static_cast<int>(3 * H)}, g.b_hh);
  op.add_input({static_cast<int>(in)}, g.x);
  op.add_input({static_cast<int>(H)}, g.h);
  op.set_output({static_cast<int>(H)});
  ASSERT_TRUE(op.prepare(k, g.rows, bf16).ok());
  std::vector<float> gh;
  if (mode == Input::Recurrent) {
    for (size_t r = 0; r < g.rows; ++r)
      for (double v : linear_ref(g.h.data() + r * H, H, g.W_hh, g.b_hh.data(), 3 * H))
        gh.push_back(static_cast<float>(v));
    op.state().recurrent = gh.data();
  }
  Hoist ho;
  if (mode == Input::Hoisted || mode == Input::HoistedFused) {
    make_hoist(k, g, 2, mode == Input::HoistedFused, ho);  // the fed-back action: 2 columns
    op.state().hoist = &ho.view;
  }
  op.run();
  // The step-0 table replaces W_hh h: no bf16 product then.
  EXPECT_LE(normalized_error(op.output(), gru_ref(g, bf16 && mode != Input::Recurrent)), 2e-6)
      << k.name << " mode " << static_cast<int>(mode) << " rows " << g.rows << " H " << H << " bf16 " << bf16;
}

class GruCellOp : public ::testing::TestWithParam<const kernels::KernelTable*> {};

TEST_P(GruCellOp, MatchesReferenceAroundTheTiles) {
  const kernels::KernelTable& k = *GetParam();
  const PathTiles t = tiles_of(k);
  std::mt19937 rng(4);
  for (size_t H : sizes_around(t.vector))
    for (size_t rows : {size_t{1}, t.rows + 1})
      for (Input mode : {Input::Plain, Input::Recurrent}) check_gru(k, random_gru(rng, rows, t.vector + 3, H), mode);
}

TEST_P(GruCellOp, HoistedInputChunkThenTail) {
  const kernels::KernelTable& k = *GetParam();
  const size_t W = tiles_of(k).vector, chunk = 4 * W;  // gru_cell_hoisted: chunks of 4 vectors, then vectors
  std::mt19937 rng(5);
  for (size_t H : {W - 1, W, W + 1, chunk - 1, chunk, chunk + 1, chunk + W, chunk + W + 3, 2 * chunk})
    for (Input mode : {Input::Hoisted, Input::HoistedFused}) check_gru(k, random_gru(rng, 3, 2 + 25 + 8, H), mode);
}

TEST_P(GruCellOp, Bf16RecurrentProductAroundItsTiles) {
  const kernels::KernelTable& k = *GetParam();
  if (!k.linear_packed_bf16) GTEST_SKIP() << k.name << " has no bf16 product on this CPU";
  std::mt19937 rng(6);
  // H: the reduction in k pairs (odd H pads a pair) around the 16-lane row rounding; 3H
  // output columns below, at and above the 64-column panel.
  for (size_t H : {1, 2, 15, 16, 17, 21, 22, 32, 33, 43, 64})
    for (size_t rows : {1, 5, 6, 7, 13})
      for (Input mode : {Input::Plain, Input::Recurrent, Input::HoistedFused})
        check_gru(k, random_gru(rng, rows, 2 + 25 + 8, H), mode, true);
}

TRAJRT_ON_EVERY_KERNEL_PATH(GruCellOp);

}  // namespace
}  // namespace trajrt::testing
