// The bi-rnn edge influence as the converter writes it: Stack of the per-edge-type
// encodings into an [E, D] sequence, then a bidirectional LSTM from a zero state returning
// [h_fwd, h_bwd, c_fwd, c_bwd]. Two steps (the vehicle case: step order matters), checked
// against a plain double-precision LSTM on every kernel path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <random>
#include <vector>

#include "graph_executor.h"
#include "trajrt/model_graph.h"

namespace trajrt {
namespace {

constexpr int kD = 5, kH = 3, kRows = 2;

struct Aligned {
  void operator()(void* p) const { std::free(p); }
};
using Buffer = std::unique_ptr<float, Aligned>;
Buffer aligned_floats(size_t n) {
  return Buffer(static_cast<float*>(std::aligned_alloc(64, (n * sizeof(float) + 63) / 64 * 64)));
}

struct Param {
  Buffer data;
  TensorView view;
};

// PyTorch's LSTM cell, gate order i, f, g, o, in double.
void reference_step(const std::vector<const float*>& w, const double* x, double* h, double* c) {
  std::vector<double> gates(4 * kH);
  for (int j = 0; j < 4 * kH; ++j) {
    double g = static_cast<double>(w[2][j]) + static_cast<double>(w[3][j]);
    for (int k = 0; k < kD; ++k) g += static_cast<double>(w[0][j * kD + k]) * x[k];
    for (int k = 0; k < kH; ++k) g += static_cast<double>(w[1][j * kH + k]) * h[k];
    gates[static_cast<size_t>(j)] = g;
  }
  auto sig = [](double v) { return 1 / (1 + std::exp(-v)); };
  for (int j = 0; j < kH; ++j) {
    const double i = sig(gates[j]), f = sig(gates[kH + j]), g = std::tanh(gates[2 * kH + j]),
                 o = sig(gates[3 * kH + j]);
    c[j] = f * c[j] + i * g;
    h[j] = o * std::tanh(c[j]);
  }
}

TEST(StackBiRnn, TwoStepsMatchAReferenceLstm) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-0.6f, 0.6f);
  const std::vector<std::vector<int>> shapes = {{4 * kH, kD}, {4 * kH, kH}, {4 * kH}, {4 * kH}};
  std::vector<Param> params(8);
  for (size_t p = 0; p < params.size(); ++p) {
    const std::vector<int>& s = shapes[p % 4];
    const size_t n = static_cast<size_t>(s[0]) * (s.size() > 1 ? static_cast<size_t>(s[1]) : 1);
    params[p].data = aligned_floats(n);
    for (size_t i = 0; i < n; ++i) params[p].data.get()[i] = u(rng);
    params[p].view = TensorView{"p" + std::to_string(p), s, params[p].data.get(), n, false};
  }

  GraphDef g;
  g.name = "birnn";
  g.values = {{"enc0", {kD}, ValueRole::Intermediate, -1},
              {"enc1", {kD}, ValueRole::Intermediate, -1},
              {"seq", {2, kD}, ValueRole::Intermediate, -1},
              {"influence", {4 * kH}, ValueRole::Intermediate, -1}};
  g.inputs = {0, 1};
  g.outputs = {3};
  OpNode stack;
  stack.kind = OpKind::Stack;
  stack.inputs = {0, 1};
  stack.outputs = {2};
  OpNode lstm;
  lstm.kind = OpKind::LSTM;
  lstm.name = "edge_influence_encoder";
  lstm.inputs = {2};
  lstm.outputs = {3};
  for (Param& p : params) lstm.params.push_back(&p.view);
  lstm.attrs = LstmAttrs{kD, kH, true, LstmStart::Zero, LstmOutput::FinalStates, false};
  g.ops = {stack, lstm};

  size_t n_paths = 0;
  const kernels::KernelTable* const* paths = kernels::available_kernels(&n_paths);
  for (size_t k = 0; k < n_paths; ++k) {
    GraphExecutor ex;
    ASSERT_TRUE(ex.prepare(g, kRows, *paths[k]).ok());
    Buffer arena = aligned_floats(ex.arena_bytes() / sizeof(float) + 1);
    ex.bind(reinterpret_cast<unsigned char*>(arena.get()));
    std::vector<double> x(kRows * 2 * kD);
    for (int r = 0; r < kRows; ++r)
      for (int e = 0; e < 2; ++e)
        for (int d = 0; d < kD; ++d) {
          const float v = u(rng);
          ex.value(e)[r * kD + d] = v;
          x[static_cast<size_t>((r * 2 + e) * kD + d)] = v;
        }
    ex.run(kRows, nullptr);
    for (int r = 0; r < kRows; ++r) {
      double hf[kH] = {}, cf[kH] = {}, hb[kH] = {}, cb[kH] = {};
      const std::vector<const float*> fwd = {params[0].data.get(), params[1].data.get(), params[2].data.get(),
                                             params[3].data.get()};
      const std::vector<const float*> bwd = {params[4].data.get(), params[5].data.get(), params[6].data.get(),
                                             params[7].data.get()};
      const double* row = &x[static_cast<size_t>(r * 2 * kD)];
      reference_step(fwd, row, hf, cf);  // edge type 0, then 1
      reference_step(fwd, row + kD, hf, cf);
      reference_step(bwd, row + kD, hb, cb);  // 1, then 0
      reference_step(bwd, row, hb, cb);
      const float* out = ex.value(3) + r * 4 * kH;
      for (int j = 0; j < kH; ++j) {
        EXPECT_NEAR(out[j], hf[j], 1e-6) << "row " << r << " h_fwd " << j;
        EXPECT_NEAR(out[kH + j], hb[j], 1e-6) << "row " << r << " h_bwd " << j;
        EXPECT_NEAR(out[2 * kH + j], cf[j], 1e-6) << "row " << r << " c_fwd " << j;
        EXPECT_NEAR(out[3 * kH + j], cb[j], 1e-6) << "row " << r << " c_bwd " << j;
      }
    }
  }
}

}  // namespace
}  // namespace trajrt
