// The outputs beyond the goldens: samples (seeded, tiling-independent), the
// full per-step mixture and the most-likely position distribution.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "../../runtime/src/random.h"
#include "../graph/test_files.h"
#include "test_scenes.h"
#include "trajrt/predictor.h"
#include "trajrt/scene_inputs.h"

namespace trajrt {
namespace {

constexpr int kT = 137;

struct Harness {
  std::unique_ptr<Predictor> predictor;
  Prediction out;
};

Harness make(const char* model_name, size_t tile_rows, int threads = 1) {
  auto model = Model::load(testing::model_path(model_name));
  EXPECT_TRUE(model.ok()) << model.status();
  PredictorOptions o;
  o.max_agents = 512;
  o.max_samples = 200;
  o.decoder_tile_rows = tile_rows;
  o.threads = threads;
  auto p = Predictor::create(*model, o);
  EXPECT_TRUE(p.ok()) << p.status();
  Harness r{std::move(p).value(), {}};
  r.out = r.predictor->make_prediction();
  return r;
}

std::vector<float> samples_of(const Prediction& out) {
  std::vector<float> v;
  for (size_t a = 0; a < out.num_agents(); ++a)
    for (int s = 0; s < out.num_samples(); ++s)
      v.insert(v.end(), out.sample(a, s), out.sample(a, s) + out.horizon() * 2);
  return v;
}

TEST(Samples, SeededReproducibleAndIndependentOfTiling) {
  auto scene = testing::eth_scene();
  PredictRequest req;
  req.all_modes = true;
  req.num_samples = 150;
  req.seed = 42;
  Harness big = make("eth_vel", 256), small = make("eth_vel", 7);
  ASSERT_TRUE(big.predictor->predict(scene.scene(), kT, req, big.out).ok());
  ASSERT_TRUE(small.predictor->predict(scene.scene(), kT, req, small.out).ok());
  ASSERT_GT(big.out.num_agents(), 1u);
  const auto a = samples_of(big.out), b = samples_of(small.out);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0) << "samples depend on the tiling";
  for (size_t i = 0; i < big.out.num_agents(); ++i)
    for (int k = 0; k < 25; ++k)
      EXPECT_EQ(std::memcmp(big.out.mode(i, k), small.out.mode(i, k), 12 * 2 * sizeof(float)), 0);

  ASSERT_TRUE(big.predictor->predict(scene.scene(), kT, req, big.out).ok());
  EXPECT_EQ(samples_of(big.out), a) << "same seed, different samples";
  req.seed = 43;
  ASSERT_TRUE(big.predictor->predict(scene.scene(), kT, req, big.out).ok());
  EXPECT_NE(samples_of(big.out), a) << "another seed gave the same samples";
}

TEST(Threads, TwoWorkersGiveBitIdenticalOutputs) {
  auto scene = testing::eth_scene();
  PredictRequest req;
  req.all_modes = true;
  req.full_distribution = true;
  req.most_likely_distribution = true;
  req.num_samples = 50;
  req.seed = 9;
  Harness one = make("eth_attention_radius_3", 64, 1), two = make("eth_attention_radius_3", 64, 2);
  for (int t : {137, 300, 500}) {
    ASSERT_TRUE(one.predictor->predict(scene.scene(), t, req, one.out).ok());
    ASSERT_TRUE(two.predictor->predict(scene.scene(), t, req, two.out).ok());
    ASSERT_EQ(one.out.num_agents(), two.out.num_agents());
    EXPECT_EQ(samples_of(one.out), samples_of(two.out)) << "t " << t;
    for (size_t a = 0; a < one.out.num_agents(); ++a) {
      EXPECT_EQ(std::memcmp(one.out.most_likely(a), two.out.most_likely(a), 24 * sizeof(float)), 0);
      for (int k = 0; k < 25; ++k)
        EXPECT_EQ(std::memcmp(one.out.mode(a, k), two.out.mode(a, k), 24 * sizeof(float)), 0);
      for (int s = 0; s < 12; ++s)
        EXPECT_EQ(std::memcmp(one.out.full_distribution(a, s), two.out.full_distribution(a, s),
                              25 * sizeof(MixtureComponent)),
                  0);
      EXPECT_EQ(
          std::memcmp(one.out.most_likely_distribution(a), two.out.most_likely_distribution(a), 12 * sizeof(Gaussian2)),
          0);
    }
  }
}

TEST(Samples, SpreadAroundTheModes) {
  // Samples of an agent lie near the span of its modes: the mean final-position distance
  // to the nearest mode endpoint is small compared to the distance travelled.
  auto scene = testing::eth_scene();
  PredictRequest req;
  req.all_modes = true;
  req.num_samples = 200;
  Harness r = make("eth_vel", 256);
  ASSERT_TRUE(r.predictor->predict(scene.scene(), kT, req, r.out).ok());
  for (size_t a = 0; a < r.out.num_agents(); ++a) {
    const float* ml = r.out.most_likely(a);
    const double travelled = std::hypot(ml[22] - ml[0], ml[23] - ml[1]);
    double mean_gap = 0;
    for (int s = 0; s < 200; ++s) {
      const float* p = r.out.sample(a, s);
      double best = 1e9;
      for (int k = 0; k < 25; ++k)
        best = std::min<double>(best, std::hypot(p[22] - r.out.mode(a, k)[22], p[23] - r.out.mode(a, k)[23]));
      mean_gap += best / 200;
    }
    EXPECT_LT(mean_gap, 0.5 * travelled + 1.0) << "agent slot " << a;
  }
}

TEST(Random, CategoricalFollowsTheProbabilities) {
  const float p[4] = {0.5f, 0.0f, 0.3f, 0.2f};
  int counts[4] = {0, 0, 0, 0};
  for (int i = 0; i < 20000; ++i) {
    RowRandom rng(7, 3, static_cast<uint64_t>(i));
    ++counts[rng.categorical(p, 4)];
  }
  EXPECT_EQ(counts[1], 0);
  EXPECT_NEAR(counts[0] / 20000.0, 0.5, 0.02);
  EXPECT_NEAR(counts[2] / 20000.0, 0.3, 0.02);
  EXPECT_NEAR(counts[3] / 20000.0, 0.2, 0.02);
}

TEST(FullDistribution, PositionModelMixesTheModesWithPz) {
  auto scene = testing::eth_scene();
  PredictRequest req;
  req.all_modes = true;
  req.full_distribution = true;
  req.most_likely_distribution = true;
  Harness r = make("eth_attention_radius_3", 256);
  ASSERT_TRUE(r.predictor->predict(scene.scene(), kT, req, r.out).ok());
  ASSERT_GT(r.out.num_agents(), 0u);
  for (size_t a = 0; a < r.out.num_agents(); ++a) {
    ASSERT_TRUE(r.out.full_distribution_in_position_space(a));
    const int z = r.out.agent(a).most_likely_z;
    for (int s = 0; s < 12; ++s) {
      const MixtureComponent* c = r.out.full_distribution(a, s);
      double total = 0;
      for (int k = 0; k < 25; ++k) {
        total += std::exp(c[k].log_weight);
        EXPECT_NEAR(std::exp(c[k].log_weight), r.out.pz(a)[k], 1e-6);
        EXPECT_NEAR(c[k].gaussian.mu[0], r.out.mode(a, k)[2 * s], 1e-5);
        EXPECT_NEAR(c[k].gaussian.mu[1], r.out.mode(a, k)[2 * s + 1], 1e-5);
        const float* cov = c[k].gaussian.cov;
        EXPECT_GT(cov[0], 0.f);
        EXPECT_GT(cov[3], 0.f);
        EXPECT_GE(cov[0] * cov[3] - cov[1] * cov[2], -1e-9f);
        EXPECT_EQ(cov[1], cov[2]);
      }
      EXPECT_NEAR(total, 1.0, 1e-5);
      const Gaussian2& ml = r.out.most_likely_distribution(a)[s];
      for (int m = 0; m < 4; ++m) EXPECT_NEAR(ml.cov[m], c[z].gaussian.cov[m], 1e-7);
      if (s > 0) {
        EXPECT_GT(c[z].gaussian.cov[0], r.out.full_distribution(a, s - 1)[z].gaussian.cov[0]);
      }
    }
  }
}

TEST(FullDistribution, VelocityModelStaysInPredStateSpace) {
  auto scene = testing::eth_scene();
  PredictRequest req;
  req.all_modes = true;
  req.full_distribution = true;
  Harness r = make("eth_vel", 256);
  ASSERT_TRUE(r.predictor->predict(scene.scene(), kT, req, r.out).ok());
  for (size_t a = 0; a < r.out.num_agents(); ++a) {
    EXPECT_FALSE(r.out.full_distribution_in_position_space(a));
    // Mode k's first position is p0 + dt * mu_0 of component k.
    const AgentTrack& track = scene.scene().agents[r.out.agent(a).scene_index];
    const double* cur = SceneInputs::state_at(track, kT);
    for (int k = 0; k < 25; ++k) {
      const MixtureComponent& c = r.out.full_distribution(a, 0)[k];
      EXPECT_NEAR(cur[0] + 0.4 * c.gaussian.mu[0], r.out.mode(a, k)[0], 1e-5);
      EXPECT_NEAR(cur[1] + 0.4 * c.gaussian.mu[1], r.out.mode(a, k)[1], 1e-5);
    }
  }
}

}  // namespace
}  // namespace trajrt
