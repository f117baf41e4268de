// What the C API (trajrt/trajrt.h) promises beyond its outputs (issue #16): an
// allocation or thread start that fails anywhere behind it is a status, never an
// exception into C or std::terminate; a rejected call leaves no stale outputs; K means
// the same in the model and predictor getters; the online predictor's handle gives
// what the C++ OnlinePredictor gives.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "allocation_counter.h"
#include "online_stream.h"
#include "test_scenes.h"
#include "trajrt/online_predictor.h"
#include "trajrt/trajrt.h"

namespace {

std::string model_file(const char* name) { return std::string(TRAJRT_TEST_MODELS_DIR) + "/" + name + ".trajrt"; }

struct CScene {
  trajrt::data::OwnedScene owned = trajrt::testing::eth_scene();
  std::vector<trajrt_agent_track> tracks;
  CScene() {
    for (const trajrt::data::OwnedAgent& a : owned.agents)
      tracks.push_back({a.id.c_str(), a.type.c_str(), a.first_timestep,
                        static_cast<int32_t>(a.states.size() / static_cast<size_t>(a.state_dim)), a.states.data(),
                        a.state_dim, a.is_robot});
  }
  trajrt_scene scene() const { return {owned.dt, tracks.data(), static_cast<uint32_t>(tracks.size()), nullptr}; }
};

trajrt_model* load(const char* name) {
  trajrt_model* model = nullptr;
  char error[256];
  EXPECT_EQ(trajrt_model_load(model_file(name).c_str(), &model, error, sizeof error), TRAJRT_OK) << error;
  return model;
}

// Fails the 1st, 2nd, ... allocation of `call` until it runs without reaching the failing
// one. Each run must return (not throw into C, not terminate): TRAJRT_INTERNAL, or
// TRAJRT_CAPACITY_EXCEEDED (how a model load reports memory), or TRAJRT_OK where the
// library recovers (std::stable_sort falls back to an in-place merge without its buffer).
// Returns how many runs failed.
template <typename Call>
long fail_each_allocation(Call call) {
  long failed = 0;
  for (long n = 1;; ++n) {
    trajrt_status s;
    bool fired;
    {
      trajrt::testing::FailAllocation fail(n);
      s = call();
      fired = fail.fired();
    }
    if (!fired) {
      EXPECT_EQ(s, TRAJRT_OK);
      return failed;
    }
    EXPECT_TRUE(s == TRAJRT_OK || s == TRAJRT_INTERNAL || s == TRAJRT_CAPACITY_EXCEEDED)
        << "allocation " << n << ": " << trajrt_status_name(s);
    failed += s != TRAJRT_OK;
  }
}

TEST(CApiPromises, EveryAllocationFailureInCreateIsAStatus) {
  trajrt_model* model = load("eth_vel");
  ASSERT_NE(model, nullptr);
  trajrt_predictor_options options = trajrt_predictor_options_default();
  options.max_agents = 8;
  options.threads = 3;  // two helper threads: the second failing to start must stop the first
  char error[128];
  trajrt_predictor* predictor = nullptr;
  const long n = fail_each_allocation([&] {
    trajrt_predictor_destroy(predictor);
    predictor = nullptr;
    return trajrt_predictor_create(model, &options, &predictor, error, sizeof error);
  });
  EXPECT_GT(n, 10);
  ASSERT_NE(predictor, nullptr);
  trajrt_predictor_destroy(predictor);

  trajrt_online_options online_options = trajrt_online_options_default();
  online_options.max_agents = 8;
  online_options.threads = 1;  // its pool is the same WorkerPool, tested above
  trajrt_online_predictor* online = nullptr;
  EXPECT_GT(fail_each_allocation([&] {
              trajrt_online_predictor_destroy(online);
              online = nullptr;
              return trajrt_online_predictor_create(model, &online_options, &online, error, sizeof error);
            }),
            10);
  trajrt_online_predictor_destroy(online);
  trajrt_model_destroy(model);
}

TEST(CApiPromises, EveryAllocationFailureInLoadIsAStatus) {
  trajrt_model* model = nullptr;
  char error[128];
  const std::string path = model_file("eth_vel");
  EXPECT_GT(fail_each_allocation([&] {
              trajrt_model_destroy(model);
              model = nullptr;
              return trajrt_model_load(path.c_str(), &model, error, sizeof error);
            }),
            10);
  trajrt_model_destroy(model);
}

TEST(CApiPromises, RejectedPredictLeavesNoStaleOutputs) {
  trajrt_model* model = load("eth_vel");
  ASSERT_NE(model, nullptr);
  const CScene eth;
  trajrt_predictor_options options = trajrt_predictor_options_default();
  options.max_agents = static_cast<uint32_t>(eth.tracks.size());
  trajrt_predictor* p = nullptr;
  ASSERT_EQ(trajrt_predictor_create(model, &options, &p, nullptr, 0), TRAJRT_OK);
  trajrt_model_destroy(model);
  trajrt_predict_request request = trajrt_predict_request_default();
  request.num_samples = 2;
  const trajrt_scene scene = eth.scene();
  ASSERT_EQ(trajrt_predict(p, &scene, 137, &request), TRAJRT_OK) << trajrt_predictor_last_error(p);
  ASSERT_GT(trajrt_predictor_num_agents(p), 0u);
  std::vector<float> pz(static_cast<size_t>(trajrt_predictor_num_modes(p)));
  ASSERT_EQ(trajrt_predictor_get_pz(p, 0, pz.data(), pz.size()), TRAJRT_OK);

  // Each is refused by the C layer itself, before the predictor runs: a NULL scene, a
  // request naming only_agents without the array.
  trajrt_predict_request bad_request = request;
  bad_request.num_only_agents = 1;
  const std::pair<const trajrt_scene*, const trajrt_predict_request*> rejected[] = {{nullptr, &request},
                                                                                    {&scene, &bad_request}};
  for (const auto& [bad_scene, bad] : rejected) {
    ASSERT_EQ(trajrt_predict(p, bad_scene, 137, bad), TRAJRT_INVALID_ARGUMENT);
    EXPECT_EQ(trajrt_predictor_num_agents(p), 0u);
    EXPECT_EQ(trajrt_predictor_num_samples(p), 0);
    EXPECT_EQ(trajrt_predictor_condition_size(p, 0), -1);
    EXPECT_EQ(trajrt_predictor_get_pz(p, 0, pz.data(), pz.size()), TRAJRT_INVALID_ARGUMENT);
    EXPECT_NE(std::string(trajrt_predictor_last_error(p)).find("no outputs"), std::string::npos)
        << trajrt_predictor_last_error(p);
    trajrt_agent_info info;
    EXPECT_EQ(trajrt_predictor_get_agent_info(p, 0, &info), TRAJRT_INVALID_ARGUMENT);
    ASSERT_EQ(trajrt_predict(p, &scene, 137, &request), TRAJRT_OK);  // and usable after
    EXPECT_EQ(trajrt_predictor_get_pz(p, 0, pz.data(), pz.size()), TRAJRT_OK);
  }
  trajrt_predictor_destroy(p);
}

// K is the values of one latent in both getters; the joint modes are K^N.
TEST(CApiPromises, LatentKMeansTheSameOnModelAndPredictor) {
  trajrt_model* model = load("ped_n2k5");
  ASSERT_NE(model, nullptr);
  EXPECT_EQ(trajrt_model_latent_n(model), 2);
  EXPECT_EQ(trajrt_model_latent_k(model), 5);
  EXPECT_EQ(trajrt_model_num_modes(model), 25);
  trajrt_predictor* p = nullptr;
  const CScene eth;
  trajrt_predictor_options options = trajrt_predictor_options_default();
  options.max_agents = options.max_neighbors = static_cast<uint32_t>(eth.tracks.size());
  ASSERT_EQ(trajrt_predictor_create(model, &options, &p, nullptr, 0), TRAJRT_OK);
  EXPECT_EQ(trajrt_predictor_latent_k(p), trajrt_model_latent_k(model));
  EXPECT_EQ(trajrt_predictor_latent_n(p), trajrt_model_latent_n(model));
  EXPECT_EQ(trajrt_predictor_num_modes(p), trajrt_model_num_modes(model));

  const trajrt_scene scene = eth.scene();
  trajrt_predict_request request = trajrt_predict_request_default();
  request.all_modes = 1;
  ASSERT_EQ(trajrt_predict(p, &scene, 137, &request), TRAJRT_OK) << trajrt_predictor_last_error(p);
  ASSERT_GT(trajrt_predictor_num_agents(p), 0u);
  std::vector<float> buffer(64);
  EXPECT_EQ(trajrt_predictor_get_latent_pz(p, 0, buffer.data(), 2 * 5), TRAJRT_OK);     // N x K
  EXPECT_EQ(trajrt_predictor_get_pz(p, 0, buffer.data(), 5), TRAJRT_INVALID_ARGUMENT);  // K^N needed
  EXPECT_EQ(trajrt_predictor_get_pz(p, 0, buffer.data(), 25), TRAJRT_OK);
  EXPECT_EQ(trajrt_predictor_get_mode(p, 0, 24, buffer.data(), buffer.size()), TRAJRT_OK);
  EXPECT_EQ(trajrt_predictor_get_mode(p, 0, 25, buffer.data(), buffer.size()), TRAJRT_INVALID_ARGUMENT);
  trajrt_predictor_destroy(p);
  trajrt_model_destroy(model);
}

// The online handle streams the same frames as the C++ OnlinePredictor and reads the same outputs.
TEST(CApiPromises, OnlineHandleGivesWhatTheCppOnlinePredictorGives) {
  trajrt_model* model = load("eth_vel");
  ASSERT_NE(model, nullptr);
  auto cpp_model = trajrt::Model::load(model_file("eth_vel"));
  ASSERT_TRUE(cpp_model.ok());
  const CScene eth;
  const trajrt::Scene scene = eth.owned.scene();
  for (int incremental : {0, 1}) {
    trajrt_online_options options = trajrt_online_options_default();
    options.incremental = incremental;
    trajrt_online_predictor* c = nullptr;
    ASSERT_EQ(trajrt_online_predictor_create(model, &options, &c, nullptr, 0), TRAJRT_OK);
    trajrt::OnlineOptions cpp_options;
    cpp_options.encoder = incremental ? trajrt::OnlineEncoder::incremental : trajrt::OnlineEncoder::window;
    auto cpp = trajrt::OnlinePredictor::create(*cpp_model, cpp_options);
    ASSERT_TRUE(cpp.ok()) << cpp.status();
    trajrt::Prediction expected = (*cpp)->make_prediction();
    trajrt_predict_request request = trajrt_predict_request_default();
    request.all_modes = 1;
    trajrt::PredictRequest cpp_request;
    cpp_request.all_modes = true;

    EXPECT_EQ(trajrt_online_predictor_num_agents(c), 0u);
    std::vector<trajrt::FrameAgent> frame;
    std::vector<trajrt_frame_agent> c_frame;
    for (int t = 100; t <= 110; ++t) {
      trajrt::testing::frame_at(scene, t, false, frame);
      c_frame.clear();
      std::vector<std::string> ids, types;  // NUL-terminated copies of the views
      ids.reserve(frame.size());
      types.reserve(frame.size());
      for (const trajrt::FrameAgent& f : frame) {
        ids.emplace_back(f.id);
        types.emplace_back(f.type);
        c_frame.push_back(
            {ids.back().c_str(), types.back().c_str(), f.state, f.state_dim, f.x, f.y, f.heading, f.is_robot ? 1 : 0});
      }
      ASSERT_EQ(trajrt_online_predictor_step(c, t, c_frame.data(), static_cast<uint32_t>(c_frame.size())), TRAJRT_OK)
          << trajrt_online_predictor_last_error(c);
      ASSERT_TRUE((*cpp)->step(t, trajrt::Frame{frame.data(), frame.size()}).ok());
    }
    ASSERT_EQ(trajrt_online_predictor_predict(c, &request), TRAJRT_OK) << trajrt_online_predictor_last_error(c);
    ASSERT_TRUE((*cpp)->predict(cpp_request, expected).ok());
    ASSERT_EQ(trajrt_online_predictor_num_agents(c), expected.num_agents());
    ASSERT_GT(expected.num_agents(), 0u);
    const int32_t PH = trajrt_online_predictor_horizon(c), K = trajrt_online_predictor_num_modes(c);
    std::vector<float> path(static_cast<size_t>(PH) * 2);
    char id[80];
    for (uint32_t a = 0; a < expected.num_agents(); ++a) {
      ASSERT_EQ(trajrt_online_predictor_get_most_likely(c, a, path.data(), path.size()), TRAJRT_OK);
      EXPECT_EQ(0, std::memcmp(path.data(), expected.most_likely(a), path.size() * sizeof(float)));
      ASSERT_EQ(trajrt_online_predictor_get_mode(c, a, K - 1, path.data(), path.size()), TRAJRT_OK);
      EXPECT_EQ(0, std::memcmp(path.data(), expected.mode(a, K - 1), path.size() * sizeof(float)));
      ASSERT_EQ(trajrt_online_predictor_get_agent_id(c, a, id, sizeof id), TRAJRT_OK);
      EXPECT_EQ(std::string(id), std::string((*cpp)->agent_id(expected.agent(a).scene_index)));
    }
    EXPECT_EQ(trajrt_online_predictor_get_agent_id(c, 0, id, 1), TRAJRT_INVALID_ARGUMENT);
    // A bad frame: an error with a message, and the outputs of the last predict still readable
    // (only a predict replaces them).
    const trajrt_frame_agent nameless{nullptr, "PEDESTRIAN", nullptr, 0, 0, 0, 0, 0};
    EXPECT_EQ(trajrt_online_predictor_step(c, 111, &nameless, 1), TRAJRT_INVALID_ARGUMENT);
    EXPECT_STRNE(trajrt_online_predictor_last_error(c), "");
    request.num_samples = options.max_samples + 1;
    EXPECT_NE(trajrt_online_predictor_predict(c, &request), TRAJRT_OK);
    EXPECT_EQ(trajrt_online_predictor_num_agents(c), 0u);
    EXPECT_EQ(trajrt_online_predictor_get_most_likely(c, 0, path.data(), path.size()), TRAJRT_INVALID_ARGUMENT);
    trajrt_online_predictor_destroy(c);
  }
  trajrt_model_destroy(model);
}

}  // namespace
