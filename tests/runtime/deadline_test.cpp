// PredictRequest::deadline_us: the most-likely path is always there, the modes held are
// the most probable ones, bit for bit those of a call without a budget, and the
// Prediction says which they are and what mass they cover. A budget that covers none,
// some and all of the modes, on one and two threads, offline and online.
//
// "Some" must not depend on the machine's speed: the tests run on a tick clock
// (tick_clock.h) under which a budget lets an exact number of claims start.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "../graph/test_files.h"
#include "decoder_rollout.h"
#include "online_stream.h"
#include "test_scenes.h"
#include "tick_clock.h"
#include "trajrt/online_predictor.h"
#include "trajrt/predictor.h"
#include "trajrt/trajrt.h"

namespace trajrt {
namespace {

using detail::kDeadlineClaimRows;

using testing::budget_for_claims;
using testing::TickClock;

// Timesteps of the ETH test scene with 10, 11 and 25 agents predicted; kBusy: the 25.
constexpr int kTimes[] = {40, 820, 960};
constexpr int kBusy = 960;

struct Rig {
  std::unique_ptr<Predictor> predictor;
  Prediction out;
};

Rig make_rig(int threads) {
  auto model = Model::load(testing::model_path("eth_vel"));
  EXPECT_TRUE(model.ok()) << model.status();
  PredictorOptions o;
  o.max_agents = 512;
  o.max_samples = 8;
  o.threads = threads;
  auto p = Predictor::create(*model, o);
  EXPECT_TRUE(p.ok()) << p.status();
  Rig r{std::move(p).value(), {}};
  r.out = r.predictor->make_prediction();
  return r;
}

PredictRequest everything() {
  PredictRequest r;
  r.all_modes = true;
  r.full_distribution = true;
  r.most_likely_distribution = true;
  r.num_samples = 8;
  r.seed = 3;
  return r;
}

bool same_bytes(const void* a, const void* b, size_t bytes) { return std::memcmp(a, b, bytes) == 0; }

// What every budgeted prediction owes the same call without a budget (`full`): the same
// most-likely outputs and samples, held modes bit-identical, the others marked as pruned
// modes are, pz renormalised over the held modes and covered_mass their p(z|x) mass.
// Returns the modes held over all agents.
int expect_held_modes_exact(const Prediction& got, const Prediction& full) {
  const int M = full.num_modes(), PH = full.horizon();
  const size_t path = static_cast<size_t>(PH) * 2 * sizeof(float);
  EXPECT_EQ(got.num_agents(), full.num_agents());
  EXPECT_GT(full.num_agents(), 0u) << "no agent predicted: the test shows nothing";
  int held_total = 0;
  for (size_t a = 0; a < full.num_agents(); ++a) {
    EXPECT_TRUE(same_bytes(got.most_likely(a), full.most_likely(a), path)) << a;
    EXPECT_TRUE(same_bytes(got.most_likely_distribution(a), full.most_likely_distribution(a), PH * sizeof(Gaussian2)));
    EXPECT_TRUE(same_bytes(got.sample(a, 0), full.sample(a, 0), full.num_samples() * path));
    EXPECT_TRUE(got.mode_kept(a, got.agent(a).most_likely_z)) << "agent " << a << ": the most likely mode is missing";
    double held_mass = 0, renormalised = 0;
    int held = 0;
    for (int k = 0; k < M; ++k) {
      EXPECT_EQ(got.pz_unpruned(a)[k], full.pz(a)[k]);
      if (!got.mode_kept(a, k)) {
        EXPECT_TRUE(std::isnan(got.mode(a, k)[0]));
        EXPECT_EQ(got.pz(a)[k], 0.f);
        for (int s = 0; s < PH; ++s) EXPECT_EQ(got.full_distribution(a, s)[k].log_weight, -INFINITY);
        continue;
      }
      ++held;
      held_mass += full.pz(a)[k];
      renormalised += got.pz(a)[k];
      EXPECT_TRUE(same_bytes(got.mode(a, k), full.mode(a, k), path)) << "agent " << a << " mode " << k;
      EXPECT_TRUE(same_bytes(got.mode_controls(a, k), full.mode_controls(a, k), PH * sizeof(ControlGaussian)));
      for (int s = 0; s < PH; ++s) {
        EXPECT_TRUE(same_bytes(&got.full_distribution(a, s)[k].gaussian, &full.full_distribution(a, s)[k].gaussian,
                               sizeof(Gaussian2)));
        EXPECT_EQ(got.full_distribution(a, s)[k].log_weight, std::log(got.pz(a)[k]));
      }
    }
    EXPECT_EQ(held, got.num_kept_modes(a));
    EXPECT_NEAR(got.covered_mass(a), held_mass, 1e-6);
    EXPECT_NEAR(got.dropped_mass(a), 1.0 - held_mass, 1e-6);
    EXPECT_NEAR(renormalised, 1.0, 1e-5);
    held_total += held;
  }
  return held_total;
}

// The priority the modes are decoded in: apart from each agent's most likely mode, no
// mode left out (of any agent) is more probable than a mode held.
void expect_most_probable_held(const Prediction& got) {
  float least_held = std::numeric_limits<float>::infinity(), most_dropped = 0.f;
  for (size_t a = 0; a < got.num_agents(); ++a)
    for (int k = 0; k < got.num_modes(); ++k) {
      if (k == got.agent(a).most_likely_z) continue;
      float& bound = got.mode_kept(a, k) ? least_held : most_dropped;
      bound = got.mode_kept(a, k) ? std::min(bound, got.pz_unpruned(a)[k]) : std::max(bound, got.pz_unpruned(a)[k]);
    }
  EXPECT_GE(least_held, most_dropped);
}

// For 1 and 2 threads and every kTimes timestep: the unbudgeted call into `full`, then
// check(full, budgeted, t, threads, predict), where predict(deadline_us) makes the same call with a
// budget into `budgeted`.
template <class Check>
void against_unbudgeted_calls(Check check) {
  auto scene = testing::eth_scene();
  for (int threads : {1, 2}) {
    Rig full = make_rig(threads), budgeted = make_rig(threads);
    for (int t : kTimes) {
      ASSERT_TRUE(full.predictor->predict(scene.scene(), t, everything(), full.out).ok());
      auto predict = [&](int64_t deadline_us) {
        PredictRequest request = everything();
        request.deadline_us = deadline_us;
        ASSERT_TRUE(budgeted.predictor->predict(scene.scene(), t, request, budgeted.out).ok());
      };
      check(full.out, budgeted.out, t, threads, predict);
    }
  }
}

TEST(Deadline, AnExpiredBudgetHoldsOnlyTheMostLikelyModes) {
  TickClock clock;
  against_unbudgeted_calls([](const Prediction& full, const Prediction& budgeted, int, int, auto predict) {
    predict(budget_for_claims(0, 1));  // 1 tick: none, on any thread count
    EXPECT_EQ(expect_held_modes_exact(budgeted, full), static_cast<int>(full.num_agents()));
    for (size_t a = 0; a < budgeted.num_agents(); ++a) {
      EXPECT_EQ(budgeted.num_kept_modes(a), 1);
      EXPECT_EQ(budgeted.pz(a)[budgeted.agent(a).most_likely_z], 1.f);
    }
  });
}

TEST(Deadline, APartialBudgetHoldsTheMostProbableModesExactly) {
  TickClock clock;
  against_unbudgeted_calls([](const Prediction& full, const Prediction& budgeted, int t, int threads, auto predict) {
    const int agents = static_cast<int>(full.num_agents());
    const int ranked = agents * (full.num_modes() - 1);
    for (int claims : {1, 3}) {
      predict(budget_for_claims(claims, threads));
      const int held = expect_held_modes_exact(budgeted, full);
      EXPECT_EQ(held, agents + std::min(ranked, claims * static_cast<int>(kDeadlineClaimRows)))
          << "t " << t << ", " << claims << " claims";
      EXPECT_LT(held, agents * full.num_modes()) << "the budget covered every mode: the test shows nothing";
      expect_most_probable_held(budgeted);
    }
  });
}

TEST(Deadline, AHugeBudgetIsBitIdenticalToNone) {
  against_unbudgeted_calls([](const Prediction& full, const Prediction& budgeted, int, int, auto predict) {
    predict(600'000'000);  // the real clock: ten minutes
    EXPECT_EQ(expect_held_modes_exact(budgeted, full), static_cast<int>(full.num_agents()) * full.num_modes());
    for (size_t a = 0; a < full.num_agents(); ++a) {
      EXPECT_TRUE(same_bytes(budgeted.pz(a), full.pz(a), full.num_modes() * sizeof(float)));
      EXPECT_EQ(budgeted.covered_mass(a), 1.f);
      for (int s = 0; s < full.horizon(); ++s)
        EXPECT_TRUE(same_bytes(budgeted.full_distribution(a, s), full.full_distribution(a, s),
                               full.num_modes() * sizeof(MixtureComponent)));
    }
  });
}

TEST(Deadline, TheRealClockKeepsTheSameContract) {
  // Whatever a 1 us budget of the real clock lets through is a consistent prediction.
  auto scene = testing::eth_scene();
  Rig full = make_rig(2), budgeted = make_rig(2);
  PredictRequest request = everything();
  ASSERT_TRUE(full.predictor->predict(scene.scene(), kBusy, request, full.out).ok());
  request.deadline_us = 1;
  ASSERT_TRUE(budgeted.predictor->predict(scene.scene(), kBusy, request, budgeted.out).ok());
  EXPECT_GE(expect_held_modes_exact(budgeted.out, full.out), static_cast<int>(full.out.num_agents()));
  expect_most_probable_held(budgeted.out);
}

TEST(Deadline, WithPruningTheBudgetDecodesAPrefixOfTheKeptModes) {
  TickClock clock;
  auto scene = testing::eth_scene();
  Rig pruned = make_rig(2), both = make_rig(2);
  PredictRequest request = everything();
  request.prune_mass = 1e-3;
  ASSERT_TRUE(pruned.predictor->predict(scene.scene(), kBusy, request, pruned.out).ok());
  request.deadline_us = budget_for_claims(1, 2);
  ASSERT_TRUE(both.predictor->predict(scene.scene(), kBusy, request, both.out).ok());
  int held = 0, kept = 0;
  for (size_t a = 0; a < pruned.out.num_agents(); ++a) {
    kept += pruned.out.num_kept_modes(a);
    held += both.out.num_kept_modes(a);
    for (int k = 0; k < pruned.out.num_modes(); ++k) {
      if (!both.out.mode_kept(a, k)) continue;
      EXPECT_TRUE(pruned.out.mode_kept(a, k)) << "agent " << a << " holds mode " << k << ", which pruning dropped";
      EXPECT_TRUE(same_bytes(both.out.mode(a, k), pruned.out.mode(a, k), pruned.out.horizon() * 2 * sizeof(float)));
    }
  }
  EXPECT_EQ(held, std::min(kept, static_cast<int>(pruned.out.num_agents() + kDeadlineClaimRows)));
  EXPECT_LT(held, kept) << "the budget covered every kept mode: the test shows nothing";
}

TEST(Deadline, TheOnlinePredictorHonoursIt) {
  TickClock clock;
  auto model = Model::load(testing::model_path("eth_vel"));
  ASSERT_TRUE(model.ok()) << model.status();
  auto scene = testing::eth_scene();
  const Scene view = scene.scene();
  for (OnlineEncoder mode : {OnlineEncoder::window, OnlineEncoder::incremental}) {
    OnlineOptions options;
    options.encoder = mode;
    options.max_agents = 64;
    options.max_samples = 8;
    options.threads = 2;
    OnlinePredictor online(*model, options);
    ASSERT_TRUE(online.status().ok()) << online.status();
    Prediction full = online.make_prediction(), budgeted = online.make_prediction();
    std::vector<FrameAgent> frame;
    for (int t = 0; t <= kBusy; ++t) {
      testing::frame_at(view, t, false, frame);
      ASSERT_TRUE(online.step(t, Frame{frame.data(), frame.size()}).ok());
    }
    PredictRequest request = everything();
    ASSERT_TRUE(online.predict(request, full).ok());
    request.deadline_us = budget_for_claims(1, options.threads);
    ASSERT_TRUE(online.predict(request, budgeted).ok());
    const int agents = static_cast<int>(full.num_agents());
    EXPECT_EQ(expect_held_modes_exact(budgeted, full),
              agents + std::min(agents * (full.num_modes() - 1), static_cast<int>(kDeadlineClaimRows)))
        << online_encoder_name(mode);
    expect_most_probable_held(budgeted);
  }
}

TEST(Deadline, TheCApiPassesTheBudgetAndReportsTheCoveredMass) {
  TickClock clock;
  auto scene = testing::eth_scene();
  std::vector<trajrt_agent_track> tracks;
  for (const auto& a : scene.agents)
    tracks.push_back({a.id.c_str(), a.type.c_str(), a.first_timestep,
                      static_cast<int32_t>(a.states.size() / static_cast<size_t>(a.state_dim)), a.states.data(),
                      a.state_dim, a.is_robot});
  const trajrt_scene c_scene{scene.dt, tracks.data(), static_cast<uint32_t>(tracks.size()), nullptr};
  trajrt_model* model = nullptr;
  ASSERT_EQ(trajrt_model_load(testing::model_path("eth_vel").c_str(), &model, nullptr, 0), TRAJRT_OK);
  trajrt_predictor_options options = trajrt_predictor_options_default();
  options.max_agents = 512;
  trajrt_predictor* predictor = nullptr;
  ASSERT_EQ(trajrt_predictor_create(model, &options, &predictor, nullptr, 0), TRAJRT_OK);
  trajrt_model_destroy(model);
  trajrt_predict_request request = trajrt_predict_request_default();
  EXPECT_EQ(request.deadline_us, 0);
  request.all_modes = 1;
  request.deadline_us = budget_for_claims(1, static_cast<int>(options.threads));
  ASSERT_EQ(trajrt_predict(predictor, &c_scene, kBusy, &request), TRAJRT_OK) << trajrt_predictor_last_error(predictor);

  Rig cpp = make_rig(1);
  PredictRequest same;
  same.all_modes = true;
  same.deadline_us = budget_for_claims(1, 1);  // make_rig(1), as the C predictor's default
  ASSERT_TRUE(cpp.predictor->predict(scene.scene(), kBusy, same, cpp.out).ok());
  ASSERT_EQ(trajrt_predictor_num_agents(predictor), cpp.out.num_agents());
  std::vector<float> pz(static_cast<size_t>(cpp.out.num_modes()));
  for (uint32_t a = 0; a < trajrt_predictor_num_agents(predictor); ++a) {
    float covered = 0.f;
    ASSERT_EQ(trajrt_predictor_get_covered_mass(predictor, a, &covered), TRAJRT_OK);
    EXPECT_EQ(covered, cpp.out.covered_mass(a));
    ASSERT_EQ(trajrt_predictor_get_pz(predictor, a, pz.data(), pz.size()), TRAJRT_OK);
    EXPECT_TRUE(same_bytes(pz.data(), cpp.out.pz(a), pz.size() * sizeof(float)));
  }
  EXPECT_EQ(trajrt_predictor_get_covered_mass(predictor, 0, nullptr), TRAJRT_INVALID_ARGUMENT);
  request.deadline_us = -1;
  EXPECT_EQ(trajrt_predict(predictor, &c_scene, kBusy, &request), TRAJRT_INVALID_ARGUMENT);
  EXPECT_NE(std::string(trajrt_predictor_last_error(predictor)).find("deadline_us"), std::string::npos);
  trajrt_predictor_destroy(predictor);
}

TEST(Deadline, ANegativeBudgetIsRefusedAndThePredictorStaysUsable) {
  auto scene = testing::eth_scene();
  Rig r = make_rig(1);
  PredictRequest request = everything();
  request.deadline_us = -5;
  const Status s = r.predictor->predict(scene.scene(), kBusy, request, r.out);
  EXPECT_EQ(s.code(), StatusCode::invalid_argument);
  EXPECT_NE(s.message().find("deadline_us = -5"), std::string::npos) << s;
  request.deadline_us = 0;
  EXPECT_TRUE(r.predictor->predict(scene.scene(), kBusy, request, r.out).ok());
}

}  // namespace
}  // namespace trajrt
