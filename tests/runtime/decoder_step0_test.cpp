// The decoder's step-0 tables (decoder_step0.h) are the products W_hh·W_0 and
// W_hh·b_0 + b_hh in double, rounded once, bit for bit: checked against a plain
// reference (the full (3H x in0) product, one column at a time) on every kernel path,
// for models of one and of two latents and of other sizes.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "decoder_step0.h"
#include "trajrt/graph_rewrites.h"
#include "trajrt/model_graph.h"

namespace trajrt::detail {
namespace {

// M[j][c] = sum_i W_hh[j][i] * W_0[i][c] in double, i increasing: [3H][in0].
std::vector<double> reference_products(const float* Whh, const float* W0, size_t H3, size_t H, size_t in0) {
  std::vector<double> m(H3 * in0, 0.0);
  for (size_t j = 0; j < H3; ++j)
    for (size_t c = 0; c < in0; ++c)
      for (size_t i = 0; i < H; ++i) m[j * in0 + c] += double(Whh[j * H + i]) * W0[i * in0 + c];
  return m;
}

class DecoderStep0Tables : public ::testing::TestWithParam<std::string> {};

TEST_P(DecoderStep0Tables, EqualThePlainProductsBitForBit) {
  auto model = Model::load(std::string(TRAJRT_TEST_MODELS_DIR) + "/" + GetParam() + ".trajrt");
  ASSERT_TRUE(model.ok()) << model.status().message();
  size_t n_paths = 0;
  const kernels::KernelTable* const* paths = kernels::available_kernels(&n_paths);
  for (const AgentModel& def : (*model)->graph().agents) {
    const Step0Table plan = plan_step0_table(def.decoder_initial, def.decoder_step);
    ASSERT_TRUE(plan.applies) << def.node_type;
    const OpNode& lin = def.decoder_initial.ops[plan.initial_linear];
    const OpNode& gru = def.decoder_step.ops[plan.step_gru];
    const size_t H = static_cast<size_t>(std::get<GruCellAttrs>(gru.attrs).hidden_size), H3 = 3 * H;
    const size_t in0 = static_cast<size_t>(std::get<LinearAttrs>(lin.attrs).in_features);
    const std::vector<double> m = reference_products(gru.params[1]->data, lin.params[0]->data, H3, H, in0);
    // Columns of M in input order, split into the z table (transposed) and U (x part).
    std::vector<float> table_z, ux_t;
    size_t col = 0;
    for (size_t s = 0; s < plan.segments.size(); ++s) {
      const int w = def.decoder_initial.values[static_cast<size_t>(plan.segments[s])].shape[0];
      for (int c = 0; c < w; ++c, ++col)
        for (size_t j = 0; j < H3; ++j) (plan.is_z[s] ? table_z : ux_t).push_back(static_cast<float>(m[j * in0 + col]));
    }
    const size_t X = ux_t.size() / H3;
    std::vector<float> ux(H3 * X);
    for (size_t c = 0; c < X; ++c)
      for (size_t j = 0; j < H3; ++j) ux[j * X + c] = ux_t[c * H3 + j];
    std::vector<float> bias(H3);
    for (size_t j = 0; j < H3; ++j) {
      double b = gru.params[3]->data[j];
      for (size_t i = 0; i < H; ++i) b += double(gru.params[1]->data[j * H + i]) * lin.params[1]->data[i];
      bias[j] = static_cast<float>(b);
    }
    for (size_t p = 0; p < n_paths; ++p) {
      const Step0Term t = build_step0_term(def, *paths[p]);
      SCOPED_TRACE(def.node_type + " on " + paths[p]->name);
      ASSERT_TRUE(t.on);
      EXPECT_EQ(t.gru_op, plan.step_gru);
      EXPECT_EQ(t.X, X);
      EXPECT_EQ(t.table_z, table_z);  // float ==: bit-identical for finite values
      EXPECT_EQ(t.bias, bias);
      std::vector<float> packed(paths[p]->packed_floats(H3, X));
      paths[p]->pack_linear(ux.data(), H3, X, packed.data());
      EXPECT_EQ(t.packed_x, packed);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, DecoderStep0Tables,
                         ::testing::Values("eth_vel", "ped_n2k5", "ped_dims_h16", "int_ee_me", "robot"));

}  // namespace
}  // namespace trajrt::detail
