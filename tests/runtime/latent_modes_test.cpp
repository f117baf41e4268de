// Several categorical latents: the joint-mode numbering (c = sum_n k_n K^(N-1-n), the
// first latent slowest, as the original's all_z_sep), the per-latent softmax and argmax,
// the joint probabilities, and a model with N = 2, K = 5 (ped_n2k5) end to end: its most
// likely path is the mode of the per-latent argmaxes, samples are seeded, pruning keeps
// the most likely mode. Samples draw each latent from its own row.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <set>
#include <vector>

#include "../../runtime/src/agent_runtime.h"
#include "../../runtime/src/random.h"
#include "../graph/test_files.h"
#include "test_scenes.h"
#include "trajrt/predictor.h"

namespace trajrt {
namespace {

using detail::latent_distribution;
using detail::mode_hot_columns;
using detail::mode_latent_value;

TEST(JointModes, NumberingFirstLatentSlowest) {
  // N = 2, K = 5: c = 5 k0 + k1.
  for (int k0 = 0; k0 < 5; ++k0)
    for (int k1 = 0; k1 < 5; ++k1) {
      const int c = 5 * k0 + k1;
      EXPECT_EQ(mode_latent_value(c, 0, 2, 5), k0);
      EXPECT_EQ(mode_latent_value(c, 1, 2, 5), k1);
      int hot[2];
      mode_hot_columns(c, 2, 5, hot);
      EXPECT_EQ(hot[0], k0);
      EXPECT_EQ(hot[1], 5 + k1);
    }
  // N = 3, K = 4: c = 16 k0 + 4 k1 + k2.
  for (int c = 0; c < 64; ++c) {
    int hot[3];
    mode_hot_columns(c, 3, 4, hot);
    EXPECT_EQ(hot[0], c / 16);
    EXPECT_EQ(hot[1], 4 + (c / 4) % 4);
    EXPECT_EQ(hot[2], 8 + c % 4);
    for (int n = 0; n < 3; ++n) EXPECT_EQ(mode_latent_value(c, n, 3, 4), hot[n] - 4 * n);
  }
  EXPECT_EQ(joint_latent_modes(2, 5), 25);
  EXPECT_EQ(joint_latent_modes(1, 25), 25);
  EXPECT_EQ(joint_latent_modes(3, 11), -1);  // 1331 > kMaxJointModes
}

TEST(JointModes, EachLatentSoftmaxedOnItsOwn) {
  // N = 3, K = 4: rows with different offsets (the mean-centring must be per row).
  const float logits[12] = {0.5f, 2.0f, -1.0f, 0.0f, 10.f, 9.f, 13.f, 10.f, -3.f, -3.5f, -2.f, -7.f};
  float rows[12], joint[64];
  const int ml = latent_distribution(logits, 3, 4, rows, joint);
  for (int n = 0; n < 3; ++n) {
    float expect[4];
    detail::softmax_centered(logits + 4 * n, 4, expect);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(rows[4 * n + k], expect[k]) << n << " " << k;
    EXPECT_NEAR(std::accumulate(rows + 4 * n, rows + 4 * n + 4, 0.0), 1.0, 1e-6);
  }
  EXPECT_EQ(ml, 16 * 1 + 4 * 2 + 2);  // argmaxes 1, 2, 2
  double total = 0;
  for (int c = 0; c < 64; ++c) {
    EXPECT_EQ(joint[c], rows[c / 16] * rows[4 + (c / 4) % 4] * rows[8 + c % 4]) << c;
    total += joint[c];
  }
  EXPECT_NEAR(total, 1.0, 1e-6);
  // N = 1: the joint distribution is p(z|x) itself, bit for bit.
  float one[4], one_joint[4], expect[4];
  EXPECT_EQ(latent_distribution(logits, 1, 4, one, one_joint), 1);
  detail::softmax_centered(logits, 4, expect);
  EXPECT_EQ(std::memcmp(one, expect, sizeof expect), 0);
  EXPECT_EQ(std::memcmp(one_joint, expect, sizeof expect), 0);
}

TEST(JointModes, SamplesDrawEachLatentFromItsOwnRow) {
  // Two latents of 3 values: the joint frequencies are the products of the rows'.
  const float rows[6] = {0.7f, 0.2f, 0.1f, 0.05f, 0.15f, 0.8f};
  constexpr int draws = 200000;
  int count[9] = {};
  RowRandom rng(5, 0, 0);
  for (int i = 0; i < draws; ++i) ++count[rng.categorical_rows(rows, 2, 3)];
  for (int c = 0; c < 9; ++c) {
    const double p = double(rows[c / 3]) * rows[3 + c % 3];
    const double sigma = std::sqrt(p * (1 - p) / draws);
    EXPECT_NEAR(double(count[c]) / draws, p, 5 * sigma + 1e-9) << c;
  }
  // One row: the plain categorical draw, the same stream.
  RowRandom a(9, 1, 2), b(9, 1, 2);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.categorical_rows(rows, 1, 3), b.categorical(rows, 3));
}

struct N2Rig {
  std::shared_ptr<const Model> model;
  std::unique_ptr<Predictor> predictor;
  data::OwnedScene scene = testing::eth_scene();
  bool predict(const PredictRequest& request, Prediction& out, int t = 960) {
    return predictor->predict(scene.scene(), t, request, out).ok();
  }
};

N2Rig make_rig(int max_samples) {
  N2Rig rig;
  auto model = Model::load(testing::model_path("ped_n2k5"));
  EXPECT_TRUE(model.ok()) << model.status();
  if (!model.ok()) return rig;
  rig.model = *model;
  PredictorOptions po;
  po.max_agents = rig.scene.agents.size();
  po.max_samples = max_samples;
  auto p = Predictor::create(rig.model, po);
  EXPECT_TRUE(p.ok()) << p.status();
  if (p.ok()) rig.predictor = std::move(*p);
  return rig;
}

TEST(TwoLatents, MostLikelyIsTheModeOfThePerLatentArgmaxes) {
  N2Rig rig = make_rig(0);
  ASSERT_TRUE(rig.predictor);
  Prediction out = rig.predictor->make_prediction();
  ASSERT_EQ(out.latent_n(), 2);
  ASSERT_EQ(out.latent_k(), 5);
  ASSERT_EQ(out.num_modes(), 25);
  PredictRequest request;
  request.all_modes = true;
  request.most_likely_distribution = true;
  size_t agents = 0;
  std::set<int> ml_modes;
  for (int t : {300, 600, 960}) {
    ASSERT_TRUE(rig.predict(request, out, t));
    for (size_t a = 0; a < out.num_agents(); ++a, ++agents) {
      const float* lp = out.latent_pz(a);
      const int k0 = static_cast<int>(std::max_element(lp, lp + 5) - lp);
      const int k1 = static_cast<int>(std::max_element(lp + 5, lp + 10) - (lp + 5));
      const int c = out.agent(a).most_likely_z;
      EXPECT_EQ(c, 5 * k0 + k1);
      ml_modes.insert(c);
      // The same decoder row gives the most likely path and its mode's path.
      EXPECT_EQ(std::memcmp(out.most_likely(a), out.mode(a, c), sizeof(float) * 2 * out.horizon()), 0);
      EXPECT_EQ(
          std::memcmp(out.most_likely_controls(a), out.mode_controls(a, c), sizeof(ControlGaussian) * out.horizon()),
          0);
      for (int m = 0; m < 25; ++m) EXPECT_EQ(out.pz(a)[m], lp[m / 5] * lp[5 + m % 5]);
      // Different latent values give different paths (z reaches the decoder in both blocks).
      EXPECT_NE(std::memcmp(out.mode(a, 5 * k0 + (k1 + 1) % 5), out.mode(a, c), sizeof(float) * 2), 0);
      EXPECT_NE(std::memcmp(out.mode(a, 5 * ((k0 + 1) % 5) + k1), out.mode(a, c), sizeof(float) * 2), 0);
    }
  }
  EXPECT_GT(agents, 5u);
}

TEST(TwoLatents, SeededSamplesAndPrunedSampling) {
  N2Rig rig = make_rig(400);
  ASSERT_TRUE(rig.predictor);
  Prediction out = rig.predictor->make_prediction(), again = rig.predictor->make_prediction();
  PredictRequest request;
  request.most_likely = false;
  request.num_samples = 400;
  request.seed = 11;
  ASSERT_TRUE(rig.predict(request, out));
  ASSERT_TRUE(rig.predict(request, again));
  ASSERT_GT(out.num_agents(), 0u);
  for (size_t a = 0; a < out.num_agents(); ++a) {
    EXPECT_EQ(std::memcmp(out.sample(a, 0), again.sample(a, 0), sizeof(float) * 2 * 400 * out.horizon()), 0);
    for (int s = 0; s < 400; ++s)
      for (int k = 0; k < 2 * out.horizon(); ++k) ASSERT_TRUE(std::isfinite(out.sample(a, s)[k]));
  }
  // Pruned sampling draws from the kept joint modes (renormalised pz()).
  request.prune_topk = 1;
  request.prune_sampling = true;
  ASSERT_TRUE(rig.predict(request, again));
  for (size_t a = 0; a < out.num_agents(); ++a) {
    EXPECT_EQ(again.num_kept_modes(a), 1);
    EXPECT_TRUE(again.mode_kept(a, again.agent(a).most_likely_z));
  }
}

TEST(TwoLatents, PruningKeepsTheMostLikelyJointMode) {
  N2Rig rig = make_rig(0);
  ASSERT_TRUE(rig.predictor);
  Prediction full = rig.predictor->make_prediction(), pruned = rig.predictor->make_prediction();
  PredictRequest request;
  request.all_modes = true;
  ASSERT_TRUE(rig.predict(request, full));
  request.prune_topk = 4;
  ASSERT_TRUE(rig.predict(request, pruned));
  ASSERT_EQ(full.num_agents(), pruned.num_agents());
  for (size_t a = 0; a < full.num_agents(); ++a) {
    EXPECT_EQ(pruned.num_kept_modes(a), 4);
    const int c = full.agent(a).most_likely_z;
    ASSERT_TRUE(pruned.mode_kept(a, c));
    EXPECT_EQ(std::memcmp(full.most_likely(a), pruned.most_likely(a), sizeof(float) * 2 * full.horizon()), 0);
    float least_kept = 1.f, most_dropped = 0.f;
    for (int m = 0; m < 25; ++m) {
      if (!pruned.mode_kept(a, m)) {
        most_dropped = std::max(most_dropped, full.pz(a)[m]);
        continue;
      }
      least_kept = std::min(least_kept, full.pz(a)[m]);
      EXPECT_EQ(std::memcmp(full.mode(a, m), pruned.mode(a, m), sizeof(float) * 2 * full.horizon()), 0) << m;
    }
    EXPECT_GE(least_kept, most_dropped);  // the kept joint modes are the most probable ones
    EXPECT_EQ(std::memcmp(full.latent_pz(a), pruned.latent_pz(a), sizeof(float) * 10), 0);
  }
}

}  // namespace
}  // namespace trajrt
