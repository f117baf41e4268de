// predict() performs zero heap allocations: every operator new in this binary
// is counted while a predict() runs (Eigen's test/nomalloc.cpp does the same).
// Error paths may allocate their message; successful calls never do.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdlib>
#include <new>

#include "../graph/test_files.h"
#include "allocation_counter.h"
#include "test_scenes.h"
#include "tick_clock.h"
#include "trajrt/predictor.h"

namespace trajrt {
namespace {

using testing::CountAllocations;

TEST(NoAllocation, CounterSeesAllocations) {
  CountAllocations counter;
  auto* v = new std::vector<int>(100);
  delete v;
  EXPECT_GE(counter.count(), 2);  // the hook works, so a zero below means something
}

TEST(NoAllocation, PredictAllocatesNothingAcrossVaryingScenes) {
  for (auto [name, threads] : {std::pair{"eth_vel", 1}, {"eth_attention_radius_3", 2}}) {
    auto model = Model::load(testing::model_path(name));
    ASSERT_TRUE(model.ok()) << model.status();
    auto scene = testing::eth_scene();
    ASSERT_GT(scene.agents.size(), 100u);
    PredictorOptions options;
    options.max_agents = 512;
    options.max_neighbors = 64;
    options.max_samples = 64;
    options.decoder_tile_rows = 100;  // several tiles per call
    options.threads = threads;        // the workers exist already; a call starts none
    auto predictor = Predictor::create(*model, options);
    ASSERT_TRUE(predictor.ok()) << predictor.status();
    Prediction out = (*predictor)->make_prediction();
    PredictRequest request;
    request.all_modes = true;
    request.most_likely_distribution = true;
    request.full_distribution = true;
    request.num_samples = 20;
    request.keep_condition = true;
    const Scene view = scene.scene();
    size_t max_agents_seen = 0, min_agents_seen = 1000, calls = 0;
    long allocations = 0;
    for (int t = 5; t < 400; t += 13) {
      request.seed = static_cast<uint64_t>(t);
      request.num_samples = (t % 3) * 10;
      Status s;
      {
        CountAllocations counter;
        s = (*predictor)->predict(view, t, request, out);
        allocations += counter.count();
      }
      ASSERT_TRUE(s.ok()) << s;
      max_agents_seen = std::max(max_agents_seen, out.num_agents());
      min_agents_seen = std::min(min_agents_seen, out.num_agents());
      ++calls;
    }
    EXPECT_EQ(allocations, 0) << name << ": heap allocations inside predict() over " << calls << " calls";
    EXPECT_GT(max_agents_seen, min_agents_seen) << "the scenes should vary in agent count";
    EXPECT_GT(max_agents_seen, 3u);
  }
}

TEST(NoAllocation, PredictUnderADeadlineAllocatesNothing) {
  // A tick clock makes the budgets cover none, some and all of the modes, on both paths
  // (pruned or not) and thread counts, whatever the machine's speed.
  testing::TickClock clock;
  auto model = Model::load(testing::model_path("eth_vel"));
  ASSERT_TRUE(model.ok()) << model.status();
  auto scene = testing::eth_scene();
  const Scene view = scene.scene();
  for (int threads : {1, 2}) {
    PredictorOptions options;
    options.max_agents = 512;
    options.max_samples = 8;
    options.threads = threads;
    auto predictor = Predictor::create(*model, options);
    ASSERT_TRUE(predictor.ok()) << predictor.status();
    Prediction out = (*predictor)->make_prediction();
    PredictRequest request;
    request.all_modes = true;
    request.full_distribution = true;
    request.num_samples = 8;
    long allocations = 0;
    const std::array<int64_t, 4> budgets{testing::budget_for_claims(0, threads), testing::budget_for_claims(1, threads),
                                         testing::budget_for_claims(4, threads), 1'000'000};
    for (int t = 5; t < 400; t += 13) {
      request.deadline_us = budgets[static_cast<size_t>(t) % budgets.size()];
      request.prune_mass = t % 3 == 0 ? 1e-3 : 0.0;
      CountAllocations counter;
      const Status s = (*predictor)->predict(view, t, request, out);
      allocations += counter.count();
      ASSERT_TRUE(s.ok()) << s;
    }
    EXPECT_EQ(allocations, 0) << threads << " threads";
  }
}

}  // namespace
}  // namespace trajrt
