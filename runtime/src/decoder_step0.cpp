#include "decoder_step0.h"

#include <algorithm>

#include "trajrt/graph_rewrites.h"

namespace trajrt::detail {

Step0Term build_step0_term(const AgentModel& def, const kernels::KernelTable& kernels) {
  Step0Term t;
  const Step0Table plan = plan_step0_table(def.decoder_initial, def.decoder_step);
  if (!plan.applies) return t;
  const OpNode& lin = def.decoder_initial.ops[plan.initial_linear];
  const OpNode& gru = def.decoder_step.ops[plan.step_gru];
  const size_t H = static_cast<size_t>(std::get<GruCellAttrs>(gru.attrs).hidden_size), H3 = 3 * H;
  const size_t in0 = static_cast<size_t>(std::get<LinearAttrs>(lin.attrs).in_features);
  if (static_cast<size_t>(std::get<LinearAttrs>(lin.attrs).out_features) != H) return t;
  const float* W0 = lin.params[0]->data;
  const float* b0 = lin.params[1]->data;
  const float* Whh = gru.params[1]->data;
  const float* bhh = gru.params[3]->data;
  auto segment_width = [&](size_t s) {
    return static_cast<size_t>(def.decoder_initial.values[static_cast<size_t>(plan.segments[s])].shape[0]);
  };
  size_t K = 0;
  for (size_t s = 0; s < plan.segments.size(); ++s) (plan.is_z[s] ? K : t.X) += segment_width(s);
  if (K + t.X != in0) return t;
  // Products in double, rounded once: W_hh·W_0 columns and W_hh·b_0 + b_hh. Each sum runs
  // over i in increasing order from 0; the i-outer loop reads W_0 row by row (a column walk
  // strides in0 floats a load, the cost that dominated create).
  std::vector<float> Ux(H3 * t.X);
  std::vector<double> acc(in0);
  t.table_z.assign(K * H3, 0.f);
  t.bias.assign(H3, 0.f);
  for (size_t j = 0; j < H3; ++j) {
    const float* wr = Whh + j * H;
    double bias = bhh[j];
    for (size_t i = 0; i < H; ++i) bias += double(wr[i]) * b0[i];
    t.bias[j] = static_cast<float>(bias);
    std::fill(acc.begin(), acc.end(), 0.0);
    for (size_t i = 0; i < H; ++i) {
      const double w = wr[i];
      const float* row = W0 + i * in0;
      for (size_t col = 0; col < in0; ++col) acc[col] += w * row[col];
    }
    size_t zc = 0, xc = 0, col = 0;
    for (size_t s = 0; s < plan.segments.size(); ++s) {
      const size_t w = segment_width(s);
      for (size_t c = 0; c < w; ++c, ++col) {
        if (plan.is_z[s])
          t.table_z[(zc++) * H3 + j] = static_cast<float>(acc[col]);
        else
          Ux[j * t.X + xc++] = static_cast<float>(acc[col]);
      }
    }
  }
  t.packed_x.resize(kernels.packed_floats(H3, t.X));
  kernels.pack_linear(Ux.data(), H3, t.X, t.packed_x.data());
  t.gru_op = plan.step_gru;
  t.on = true;
  return t;
}

DecoderStep0 build_decoder_step0(const std::vector<AgentRuntime>& agents, const kernels::KernelTable& kernels) {
  DecoderStep0 all;
  all.reserve(agents.size());
  for (const AgentRuntime& ar : agents) all.push_back(build_step0_term(*ar.def, kernels));
  return all;
}

}  // namespace trajrt::detail
