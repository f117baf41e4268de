// Latent-mode pruning is exact where it claims to be: the most-likely path never
// changes, kept modes are bit-identical to the unpruned ones, the kept mass reaches
// 1 - eps, and pruned modes are marked, not silently stale.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "../../runtime/src/mode_pruning.h"
#include "../graph/test_files.h"
#include "test_scenes.h"
#include "trajrt/predictor.h"

namespace trajrt {
namespace {

struct PruningRig {
  std::unique_ptr<Predictor> predictor;
  Prediction out;
};

PruningRig make() {
  auto model = Model::load(testing::model_path("eth_attention_radius_3"));
  EXPECT_TRUE(model.ok()) << model.status();
  PredictorOptions o;
  o.max_agents = 512;
  o.max_samples = 20;
  auto p = Predictor::create(*model, o);
  EXPECT_TRUE(p.ok()) << p.status();
  PruningRig r{std::move(p).value(), {}};
  r.out = r.predictor->make_prediction();
  return r;
}

TEST(ModePruning, SelectsTheSmallestSetReachingTheMass) {
  const float pz[5] = {0.1f, 0.6f, 0.05f, 0.25f, 0.0f};
  unsigned char kept[5];
  int order[5];
  EXPECT_EQ(detail::select_modes(pz, 5, 0.1, 0, kept, order), 3);  // 0.6 + 0.25 = 0.85 < 0.9, + 0.1
  EXPECT_EQ(detail::select_modes(pz, 5, 0.2, 0, kept, order), 2);
  EXPECT_EQ(detail::select_modes(pz, 5, 0.01, 0, kept, order), 4);
  EXPECT_TRUE(kept[1] && kept[3] && kept[0] && kept[2] && !kept[4]);
  EXPECT_EQ(detail::select_modes(pz, 5, 0.0, 2, kept, order), 2);
  EXPECT_TRUE(kept[1] && kept[3]);
  EXPECT_EQ(detail::select_modes(pz, 5, 0.5, 3, kept, order), 1);  // 0.6 >= 0.5 already
}

TEST(ModePruning, ExactWhereItClaims) {
  auto scene = testing::eth_scene();
  PruningRig full = make(), pruned = make();
  PredictRequest base;
  base.all_modes = true;
  base.full_distribution = true;
  const double kEps[3] = {1e-2, 1e-3, 1e-4};
  int pruned_something[3] = {0, 0, 0};  // agents with a mode pruned, per eps
  // Scene timesteps with 4, 8 and 5 predicted agents (ETH has none at many others).
  for (int t : {137, 400, 900}) {
    ASSERT_TRUE(full.predictor->predict(scene.scene(), t, base, full.out).ok());
    ASSERT_GT(full.out.num_agents(), 0u) << "t = " << t << " predicts nobody: the test shows nothing";
    for (size_t eps_index = 0; eps_index < 3; ++eps_index) {
      const double eps = kEps[eps_index];
      PredictRequest req = base;
      req.prune_mass = eps;
      ASSERT_TRUE(pruned.predictor->predict(scene.scene(), t, req, pruned.out).ok());
      ASSERT_EQ(pruned.out.num_agents(), full.out.num_agents());
      for (size_t a = 0; a < full.out.num_agents(); ++a) {
        // The most-likely path is unchanged, bit for bit.
        EXPECT_EQ(std::memcmp(pruned.out.most_likely(a), full.out.most_likely(a), 24 * sizeof(float)), 0);
        double kept_mass = 0, renormalised = 0;
        int kept = 0;
        for (int k = 0; k < 25; ++k) {
          EXPECT_EQ(pruned.out.pz_unpruned(a)[k], full.out.pz(a)[k]);
          if (!pruned.out.mode_kept(a, k)) {
            EXPECT_TRUE(std::isnan(pruned.out.mode(a, k)[0]));
            EXPECT_TRUE(std::isinf(pruned.out.full_distribution(a, 0)[k].log_weight));
            continue;
          }
          ++kept;
          kept_mass += full.out.pz(a)[k];
          renormalised += pruned.out.pz(a)[k];
          // Kept modes are decoded exactly as unpruned.
          EXPECT_EQ(std::memcmp(pruned.out.mode(a, k), full.out.mode(a, k), 24 * sizeof(float)), 0);
        }
        EXPECT_TRUE(pruned.out.mode_kept(a, pruned.out.agent(a).most_likely_z));
        EXPECT_EQ(kept, pruned.out.num_kept_modes(a));
        EXPECT_GE(kept_mass, 1.0 - eps - 1e-6);
        EXPECT_NEAR(pruned.out.dropped_mass(a), 1.0 - kept_mass, 1e-5);
        EXPECT_NEAR(renormalised, 1.0, 1e-5);
        pruned_something[eps_index] += kept < 25;
      }
    }
    PredictRequest top = base;
    top.prune_topk = 3;
    ASSERT_TRUE(pruned.predictor->predict(scene.scene(), t, top, pruned.out).ok());
    for (size_t a = 0; a < pruned.out.num_agents(); ++a) EXPECT_EQ(pruned.out.num_kept_modes(a), 3);
  }
  // An agent whose p(z|x) is spread keeps all 25 modes at a small eps; across the 17 agents
  // some must prune, or the checks above compared nothing.
  for (size_t i = 0; i < 3; ++i) EXPECT_GT(pruned_something[i], 0) << "eps " << kEps[i] << " pruned nothing";
}

TEST(ModePruning, SamplesFollowTheFullDistributionUnlessAsked) {
  auto scene = testing::eth_scene();
  PruningRig a = make(), b = make();
  PredictRequest req;
  req.all_modes = true;
  req.num_samples = 20;
  req.seed = 5;
  ASSERT_TRUE(a.predictor->predict(scene.scene(), 137, req, a.out).ok());
  req.prune_mass = 1e-2;
  ASSERT_TRUE(b.predictor->predict(scene.scene(), 137, req, b.out).ok());
  for (size_t i = 0; i < a.out.num_agents(); ++i)
    EXPECT_EQ(std::memcmp(a.out.sample(i, 0), b.out.sample(i, 0), 20 * 24 * sizeof(float)), 0);
  req.prune_sampling = true;
  ASSERT_TRUE(b.predictor->predict(scene.scene(), 137, req, b.out).ok());
  for (size_t i = 0; i < b.out.num_agents(); ++i)
    for (int s = 0; s < 20; ++s) EXPECT_TRUE(std::isfinite(b.out.sample(i, s)[23]));
  // A samples-only request draws from the same pruned p(z|x) as one that also decodes
  // the modes (the kept set is computed for it too): top-1 makes every draw argmax z.
  PredictRequest with_modes;
  with_modes.all_modes = true;
  with_modes.num_samples = 20;
  with_modes.seed = 9;
  with_modes.prune_topk = 1;
  with_modes.prune_sampling = true;
  PredictRequest samples_only = with_modes;
  samples_only.all_modes = false;
  samples_only.most_likely = false;
  ASSERT_TRUE(a.predictor->predict(scene.scene(), 137, with_modes, a.out).ok());
  ASSERT_TRUE(b.predictor->predict(scene.scene(), 137, samples_only, b.out).ok());
  ASSERT_EQ(a.out.num_agents(), b.out.num_agents());
  for (size_t i = 0; i < a.out.num_agents(); ++i) {
    EXPECT_EQ(b.out.num_kept_modes(i), 1);
    EXPECT_EQ(std::memcmp(a.out.sample(i, 0), b.out.sample(i, 0), 20 * 24 * sizeof(float)), 0) << "agent " << i;
  }
  samples_only.prune_sampling = false;  // without it: the full p(z|x), as an unpruned request
  PredictRequest unpruned = samples_only;
  unpruned.prune_topk = 0;
  ASSERT_TRUE(a.predictor->predict(scene.scene(), 137, unpruned, a.out).ok());
  ASSERT_TRUE(b.predictor->predict(scene.scene(), 137, samples_only, b.out).ok());
  for (size_t i = 0; i < a.out.num_agents(); ++i)
    EXPECT_EQ(std::memcmp(a.out.sample(i, 0), b.out.sample(i, 0), 20 * 24 * sizeof(float)), 0) << "agent " << i;
  PredictRequest bad;
  bad.prune_mass = 1.0;
  EXPECT_EQ(a.predictor->predict(scene.scene(), 137, bad, a.out).code(), StatusCode::invalid_argument);
}

}  // namespace
}  // namespace trajrt
