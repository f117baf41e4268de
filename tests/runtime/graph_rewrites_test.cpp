// The load-time rewrites (graph_rewrites.h) leave every graph's outputs unchanged:
// each released model's decoder step body (and those of models of other sizes and of two
// latents), run as written and rewritten on random inputs over a 12-step loop on every
// kernel path, and the plan inspect prints.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <initializer_list>
#include <random>
#include <string>
#include <vector>

#include "graph_executor.h"
#include "trajrt/graph_rewrites.h"
#include "trajrt/model_graph.h"

namespace trajrt {
namespace {

std::vector<const kernels::KernelTable*> paths() {
  size_t n = 0;
  const kernels::KernelTable* const* t = kernels::available_kernels(&n);
  return {t, t + n};
}

// Binds each executor to an arena of its own, 64-byte aligned, kept in `arenas`.
void bind_arenas(std::vector<std::vector<unsigned char>>& arenas, std::initializer_list<GraphExecutor*> executors) {
  arenas.clear();
  arenas.reserve(executors.size());
  for (GraphExecutor* e : executors) {
    std::vector<unsigned char>& v = arenas.emplace_back(e->arena_bytes() + 64);
    e->bind(v.data() + (64 - reinterpret_cast<uintptr_t>(v.data()) % 64) % 64);
  }
}

class DecoderStepRewrites : public ::testing::TestWithParam<std::string> {};

TEST_P(DecoderStepRewrites, OutputsUnchangedOverTheStepLoop) {
  auto model = Model::load(std::string(TRAJRT_TEST_MODELS_DIR) + "/" + GetParam() + ".trajrt");
  ASSERT_TRUE(model.ok()) << model.status().message();
  for (const AgentModel& agent : (*model)->graph().agents) {
    const GraphDef& g = agent.decoder_step;
    const std::vector<int> invariant = decoder_loop_invariants(g);
    const GraphRewrites plan = plan_rewrites(g, invariant);
    ASSERT_EQ(plan.linear_fusions.size(), 1u) << "the GMM heads";
    EXPECT_EQ(plan.linear_fusions[0].ops.size(), 3u) << "mus, log_sigmas, corrs";
    const int log_pis = g.find_output(ValueRole::GmmLogPis);
    ASSERT_EQ(plan.unread_heads.size(), 1u) << "log_pis of the one GMM component";
    ASSERT_EQ(plan.gru_hoists.size(), 1u);
    EXPECT_TRUE(plan.gru_hoists[0].fused_cell);
    const int h_in = g.find_input(ValueRole::DecoderHidden), a_in = g.find_input(ValueRole::DecoderAction);
    const int h_out = g.find_output(ValueRole::DecoderHidden), mus = g.find_output(ValueRole::GmmMus);
    ASSERT_GE(h_in, 0);
    for (const kernels::KernelTable* k : paths()) {
      constexpr size_t rows = 13;
      GraphExecutor plain, rewritten;
      ASSERT_TRUE(plain.prepare(g, rows, *k, invariant, false).ok());
      ASSERT_TRUE(rewritten.prepare(g, rows, *k, invariant, true).ok());
      EXPECT_EQ(plain.hoisted_ops(), 0u);
      EXPECT_EQ(rewritten.hoisted_ops(), 1u);
      std::vector<std::vector<unsigned char>> arenas;
      bind_arenas(arenas, {&plain, &rewritten});
      std::mt19937 rng(3);
      std::normal_distribution<float> normal;
      for (int v : g.inputs) {
        const size_t n = rows * plain.size(v);
        for (size_t i = 0; i < n; ++i) plain.value(v)[i] = rewritten.value(v)[i] = normal(rng);
      }
      rewritten.begin_loop(rows);
      double worst = 0, first_step = 0;
      for (int step = 0; step < 12; ++step) {
        if (step == 1) first_step = worst;
        plain.run(rows, nullptr);
        rewritten.run(rows, nullptr);
        for (int v : g.outputs) {
          if (v == log_pis) {  // not computed: it keeps log 1, the weight of the only component
            for (size_t i = 0; i < rows; ++i) EXPECT_EQ(rewritten.value(v)[i], 0.f);
            continue;
          }
          for (size_t i = 0; i < rows * plain.size(v); ++i)
            worst = std::max(worst, std::fabs(double(plain.value(v)[i]) - rewritten.value(v)[i]) /
                                        std::max(1.0, std::fabs(double(plain.value(v)[i]))));
        }
        // Feed back as the decoder does: h and the GMM mean.
        for (GraphExecutor* e : {&plain, &rewritten}) {
          std::copy(e->value(h_out), e->value(h_out) + rows * e->size(h_out), e->value(h_in));
          std::copy(e->value(mus), e->value(mus) + rows * e->size(mus), e->value(a_in));
        }
      }
      // Relative to the value (at least 1). The rewrites only re-associate float sums: one
      // step agrees to a few ulps; 12 steps fed back on random (untrained-range) inputs
      // amplify that, so the loop gets a looser bound (the goldens check the real inputs).
      EXPECT_LE(first_step, 4e-6) << GetParam() << " " << agent.node_type << " on " << k->name << ", step 0";
      EXPECT_LE(worst, 1e-4) << GetParam() << " " << agent.node_type << " on " << k->name;
    }
  }
}

TEST_P(DecoderStepRewrites, SharedRowsGiveTheSameHoist) {
  // Rows in agent groups sharing x, z one-hot: the per-agent product plus the W_z row
  // gather equals the per-row product of the hoist.
  auto model = Model::load(std::string(TRAJRT_TEST_MODELS_DIR) + "/" + GetParam() + ".trajrt");
  ASSERT_TRUE(model.ok()) << model.status().message();
  for (const AgentModel& agent : (*model)->graph().agents) {
    const GraphDef& g = agent.decoder_step;
    const int z = g.find_input(ValueRole::LatentSample), x = g.find_input(ValueRole::Condition);
    const int h_out = g.find_output(ValueRole::DecoderHidden);
    ASSERT_GE(z, 0);
    const std::vector<size_t> group_begin = {0, 3, 4, 11, 13};
    // z is N one-hot blocks of K (N latents): hot[r * N + n] is where block n has its one.
    const size_t N = static_cast<size_t>((*model)->hyperparameters.latent_n);
    std::vector<int> hot(13 * N);
    std::mt19937 rng(8);
    std::normal_distribution<float> normal;
    for (const kernels::KernelTable* k : paths()) {
      GraphExecutor per_row, shared;
      const size_t rows = 13;
      ASSERT_TRUE(per_row.prepare(g, rows, *k, decoder_loop_invariants(g)).ok());
      ASSERT_TRUE(shared.prepare(g, rows, *k, decoder_loop_invariants(g)).ok());
      std::vector<std::vector<unsigned char>> arenas;
      bind_arenas(arenas, {&per_row, &shared});
      for (int v : g.inputs)
        for (size_t i = 0; i < rows * per_row.size(v); ++i) per_row.value(v)[i] = shared.value(v)[i] = normal(rng);
      const size_t K = per_row.size(z), X = per_row.size(x), block = K / N;
      for (size_t gi = 0; gi + 1 < group_begin.size(); ++gi)
        for (size_t r = group_begin[gi]; r < group_begin[gi + 1]; ++r) {
          for (size_t n = 0; n < N; ++n) hot[r * N + n] = static_cast<int>(n * block + (r * 7 + gi + 3 * n) % block);
          for (GraphExecutor* e : {&per_row, &shared}) {
            std::fill(e->value(z) + r * K, e->value(z) + (r + 1) * K, 0.f);
            for (size_t n = 0; n < N; ++n) e->value(z)[r * K + static_cast<size_t>(hot[r * N + n])] = 1.f;
            std::copy(e->value(x) + group_begin[gi] * X, e->value(x) + (group_begin[gi] + 1) * X, e->value(x) + r * X);
          }
        }
      per_row.begin_loop(rows);
      shared.begin_loop(rows, LoopRows{hot.data(), group_begin.data(), group_begin.size() - 1, N});
      per_row.run(rows, nullptr);
      shared.run(rows, nullptr);
      for (size_t i = 0; i < rows * per_row.size(h_out); ++i)
        ASSERT_NEAR(per_row.value(h_out)[i], shared.value(h_out)[i], 2e-6f) << agent.node_type << " on " << k->name;
    }
  }
}

// Besides the released sizes: other encoder / decoder sizes and horizon (ped_dims_h16,
// dec_rnn_dim 64), and two latents (ped_n2k5: z is two one-hot blocks).
// The decoder's workers: the second executor reads the first one's packed weights
// (share_weights_of) and feeds h back by swapping buffers (swap_values), the first by
// copying: the same bits over the step loop on every path and precision.
TEST_P(DecoderStepRewrites, SharedWeightsAndSwappedStateGiveTheSameLoop) {
  auto model = Model::load(std::string(TRAJRT_TEST_MODELS_DIR) + "/" + GetParam() + ".trajrt");
  ASSERT_TRUE(model.ok()) << model.status().message();
  const GraphDef& g = (*model)->graph().agents[0].decoder_step;
  const int h_in = g.find_input(ValueRole::DecoderHidden), a_in = g.find_input(ValueRole::DecoderAction);
  const int h_out = g.find_output(ValueRole::DecoderHidden), mus = g.find_output(ValueRole::GmmMus);
  for (const kernels::KernelTable* k : paths())
    for (Precision p : {Precision::fp32, Precision::bf16}) {
      if (p == Precision::bf16 && !k->linear_packed_bf16) continue;
      constexpr size_t rows = 9;
      GraphExecutor copying, swapping, other_graph;
      ASSERT_TRUE(copying.prepare(g, rows, *k, decoder_loop_invariants(g), true, p).ok());
      ASSERT_TRUE(swapping.prepare(g, rows, *k, decoder_loop_invariants(g), true, p).ok());
      ASSERT_FALSE(swapping.shares_weights_with(copying));
      swapping.share_weights_of(copying);
      ASSERT_TRUE(swapping.shares_weights_with(copying)) << k->name;
      const GraphDef& initial = (*model)->graph().agents[0].decoder_initial;
      ASSERT_TRUE(other_graph.prepare(initial, rows, *k).ok());
      other_graph.share_weights_of(copying);  // another graph: keeps its own
      EXPECT_FALSE(other_graph.shares_weights_with(copying));
      std::vector<std::vector<unsigned char>> arenas;
      bind_arenas(arenas, {&copying, &swapping});
      std::mt19937 rng(4);
      std::normal_distribution<float> normal;
      for (int v : g.inputs)
        for (size_t i = 0; i < rows * copying.size(v); ++i) copying.value(v)[i] = swapping.value(v)[i] = normal(rng);
      copying.begin_loop(rows);
      swapping.begin_loop(rows);
      for (int step = 0; step < 12; ++step) {
        copying.run(rows, nullptr);
        swapping.run(rows, nullptr);
        for (int v : g.outputs)
          ASSERT_EQ(0, std::memcmp(copying.value(v), swapping.value(v), rows * copying.size(v) * sizeof(float)))
              << GetParam() << " on " << k->name << " " << precision_name(p) << ", step " << step;
        std::copy(copying.value(h_out), copying.value(h_out) + rows * copying.size(h_out), copying.value(h_in));
        swapping.swap_values(h_in, h_out);
        for (GraphExecutor* e : {&copying, &swapping})
          std::copy(e->value(mus), e->value(mus) + rows * e->size(mus), e->value(a_in));
      }
    }
}

INSTANTIATE_TEST_SUITE_P(Models, DecoderStepRewrites,
                         ::testing::Values("eth_vel", "zara1_attention_radius_3", "int_ee_me", "ped_dims_h16",
                                           "ped_n2k5"));

TEST(GraphRewrites, DescribedForInspect) {
  auto model = Model::load(std::string(TRAJRT_TEST_MODELS_DIR) + "/eth_vel.trajrt");
  ASSERT_TRUE(model.ok());
  const GraphDef& g = (*model)->graph().agents[0].decoder_step;
  const auto lines = plan_rewrites(g, decoder_loop_invariants(g)).describe(g);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_NE(lines[0].find("skip Linear [2]: log_pis of a one-component GMM is not read (its weight is 1)"),
            std::string::npos)
      << lines[0];
  EXPECT_NE(lines[1].find("fuse Linear [3], [4], [5] on h_next into one [5,128] product"), std::string::npos)
      << lines[1];
  EXPECT_NE(lines[2].find(
                "hoist W_ih*[z, x] of GRUCell [1] out of the step loop (z one-hot: a row gather, x once per agent)"),
            std::string::npos)
      << lines[2];
  const Step0Table t = plan_step0_table((*model)->graph().agents[0].decoder_initial, g);
  EXPECT_TRUE(t.applies);
  EXPECT_EQ(t.step_gru, 1u);
  EXPECT_EQ(t.is_z, (std::vector<bool>{true, false}));
  // Without loop invariants nothing is hoisted; the encoder has nothing to fuse.
  EXPECT_TRUE(plan_rewrites(g, {}).gru_hoists.empty());
}

}  // namespace
}  // namespace trajrt
