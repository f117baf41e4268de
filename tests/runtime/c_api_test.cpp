// The C API (trajrt/trajrt.h) gives what the C++ API gives, and reports every
// misuse as a status with a message instead of crashing.
#include "trajrt/trajrt.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "test_scenes.h"
#include "trajrt/predictor.h"

namespace {

const std::string kModel = std::string(TRAJRT_TEST_MODELS_DIR) + "/eth_vel.trajrt";

TEST(CApi, VersionAndStatusNames) {
  EXPECT_STREQ(trajrt_version(), TRAJRT_VERSION_STRING);
  EXPECT_EQ(trajrt_version_number(), static_cast<uint32_t>(TRAJRT_VERSION_NUMBER));
  EXPECT_STREQ(trajrt_status_name(TRAJRT_OK), "ok");
  EXPECT_STREQ(trajrt_status_name(TRAJRT_CORRUPT_MODEL), "corrupt_model");
  EXPECT_STREQ(trajrt_status_name(static_cast<trajrt_status>(99)), "unknown");
}

TEST(CApi, LoadErrorsComeWithAMessage) {
  trajrt_model* model = reinterpret_cast<trajrt_model*>(1);
  char error[64];
  EXPECT_EQ(trajrt_model_load("/nonexistent.trajrt", &model, error, sizeof error), TRAJRT_NOT_FOUND);
  EXPECT_EQ(model, nullptr);
  EXPECT_NE(std::string(error).find("not_found"), std::string::npos) << error;
  EXPECT_LT(std::strlen(error), sizeof error);
  EXPECT_EQ(trajrt_model_load(nullptr, &model, nullptr, 0), TRAJRT_INVALID_ARGUMENT);
  EXPECT_EQ(trajrt_predictor_create(nullptr, nullptr, nullptr, error, sizeof error), TRAJRT_INVALID_ARGUMENT);
  trajrt_model_destroy(nullptr);
  trajrt_predictor_destroy(nullptr);
}

TEST(CApi, PredictsWhatTheCppApiPredicts) {
  trajrt_model* model = nullptr;
  char error[256];
  ASSERT_EQ(trajrt_model_load(kModel.c_str(), &model, error, sizeof error), TRAJRT_OK) << error;
  EXPECT_EQ(trajrt_model_dt(model), 0.4f);
  const int32_t PH = trajrt_model_prediction_horizon(model), K = trajrt_model_num_modes(model);
  EXPECT_EQ(trajrt_model_latent_n(model), 1);
  EXPECT_EQ(trajrt_model_latent_k(model), K);  // one latent: K^1 modes
  EXPECT_EQ(PH, 12);
  EXPECT_EQ(K, 25);
  ASSERT_EQ(trajrt_model_num_agent_types(model), 1u);
  EXPECT_STREQ(trajrt_model_agent_type_name(model, 0), "PEDESTRIAN");
  EXPECT_EQ(trajrt_model_agent_type_name(model, 1), nullptr);
  EXPECT_EQ(trajrt_model_state_dim(model, "PEDESTRIAN"), 6);
  EXPECT_EQ(trajrt_model_state_dim(model, "VEHICLE"), -1);

  trajrt::data::OwnedScene eth = trajrt::testing::eth_scene();
  ASSERT_FALSE(eth.agents.empty());
  std::vector<trajrt_agent_track> tracks;
  for (const trajrt::data::OwnedAgent& a : eth.agents)
    tracks.push_back({a.id.c_str(), a.type.c_str(), a.first_timestep,
                      static_cast<int32_t>(a.states.size() / static_cast<size_t>(a.state_dim)), a.states.data(),
                      a.state_dim, a.is_robot});
  const trajrt_scene scene{eth.dt, tracks.data(), static_cast<uint32_t>(tracks.size()), nullptr};

  trajrt_predictor_options options = trajrt_predictor_options_default();
  options.max_agents = static_cast<uint32_t>(tracks.size());
  options.max_neighbors = options.max_agents;
  options.max_samples = 20;
  trajrt_predictor* predictor = nullptr;
  ASSERT_EQ(trajrt_predictor_create(model, &options, &predictor, error, sizeof error), TRAJRT_OK) << error;
  trajrt_model_destroy(model);  // the predictor keeps the model alive

  trajrt_predict_request request = trajrt_predict_request_default();
  request.all_modes = 1;
  request.most_likely_distribution = 1;
  request.full_distribution = 1;
  request.num_samples = 5;
  request.seed = 3;
  request.keep_condition = 1;
  ASSERT_EQ(trajrt_predict(predictor, &scene, 137, &request), TRAJRT_OK) << trajrt_predictor_last_error(predictor);
  EXPECT_STREQ(trajrt_predictor_last_error(predictor), "");

  // The same through the C++ API.
  auto cpp_model = trajrt::Model::load(kModel);
  ASSERT_TRUE(cpp_model.ok());
  trajrt::PredictorOptions cpp_options;
  cpp_options.max_agents = options.max_agents;
  cpp_options.max_neighbors = options.max_neighbors;
  cpp_options.max_samples = 20;
  auto cpp = trajrt::Predictor::create(*cpp_model, cpp_options);
  ASSERT_TRUE(cpp.ok());
  trajrt::Prediction out = (*cpp)->make_prediction();
  trajrt::PredictRequest cpp_request;
  cpp_request.all_modes = cpp_request.most_likely_distribution = cpp_request.full_distribution = true;
  cpp_request.num_samples = 5;
  cpp_request.seed = 3;
  cpp_request.keep_condition = true;
  ASSERT_TRUE((*cpp)->predict(eth.scene(), 137, cpp_request, out).ok());

  ASSERT_EQ(trajrt_predictor_num_agents(predictor), out.num_agents());
  ASSERT_GT(out.num_agents(), 0u);
  EXPECT_EQ(trajrt_predictor_horizon(predictor), PH);
  EXPECT_EQ(trajrt_predictor_latent_k(predictor), K);
  EXPECT_EQ(trajrt_predictor_latent_n(predictor), 1);
  EXPECT_EQ(trajrt_predictor_num_modes(predictor), K);
  EXPECT_EQ(trajrt_predictor_num_samples(predictor), 5);
  std::vector<float> path(2 * PH), pz(K);
  std::vector<trajrt_gaussian2> dist(PH);
  std::vector<trajrt_control_gaussian> controls(PH);
  std::vector<trajrt_mixture_component> mix(K);
  for (uint32_t a = 0; a < trajrt_predictor_num_agents(predictor); ++a) {
    trajrt_agent_info info;
    ASSERT_EQ(trajrt_predictor_get_agent_info(predictor, a, &info), TRAJRT_OK);
    EXPECT_EQ(info.scene_index, out.agent(a).scene_index);
    EXPECT_EQ(info.most_likely_z, out.agent(a).most_likely_z);
    ASSERT_EQ(trajrt_predictor_get_most_likely(predictor, a, path.data(), path.size()), TRAJRT_OK);
    EXPECT_EQ(0, std::memcmp(path.data(), out.most_likely(a), path.size() * sizeof(float)));
    ASSERT_EQ(trajrt_predictor_get_pz(predictor, a, pz.data(), pz.size()), TRAJRT_OK);
    EXPECT_EQ(0, std::memcmp(pz.data(), out.pz(a), pz.size() * sizeof(float)));
    ASSERT_EQ(trajrt_predictor_get_latent_pz(predictor, a, pz.data(), pz.size()), TRAJRT_OK);
    EXPECT_EQ(0, std::memcmp(pz.data(), out.latent_pz(a), pz.size() * sizeof(float)));
    ASSERT_EQ(trajrt_predictor_get_mode(predictor, a, K - 1, path.data(), path.size()), TRAJRT_OK);
    EXPECT_EQ(0, std::memcmp(path.data(), out.mode(a, K - 1), path.size() * sizeof(float)));
    ASSERT_EQ(trajrt_predictor_get_sample(predictor, a, 4, path.data(), path.size()), TRAJRT_OK);
    EXPECT_EQ(0, std::memcmp(path.data(), out.sample(a, 4), path.size() * sizeof(float)));
    ASSERT_EQ(trajrt_predictor_get_most_likely_distribution(predictor, a, dist.data(), dist.size()), TRAJRT_OK);
    EXPECT_EQ(0, std::memcmp(dist.data(), out.most_likely_distribution(a), dist.size() * sizeof(dist[0])));
    ASSERT_EQ(trajrt_predictor_get_most_likely_controls(predictor, a, controls.data(), controls.size()), TRAJRT_OK);
    EXPECT_EQ(0, std::memcmp(controls.data(), out.most_likely_controls(a), controls.size() * sizeof(controls[0])));
    ASSERT_EQ(trajrt_predictor_get_mode_controls(predictor, a, 2, controls.data(), controls.size()), TRAJRT_OK);
    EXPECT_EQ(0, std::memcmp(controls.data(), out.mode_controls(a, 2), controls.size() * sizeof(controls[0])));
    ASSERT_EQ(trajrt_predictor_get_full_distribution(predictor, a, PH - 1, mix.data(), mix.size()), TRAJRT_OK);
    EXPECT_EQ(0, std::memcmp(mix.data(), out.full_distribution(a, PH - 1), mix.size() * sizeof(mix[0])));
    const int32_t X = trajrt_predictor_condition_size(predictor, a);
    ASSERT_GT(X, 0);
    std::vector<float> x(static_cast<size_t>(X));
    ASSERT_EQ(trajrt_predictor_get_condition(predictor, a, x.data(), x.size()), TRAJRT_OK);
    EXPECT_EQ(0, std::memcmp(x.data(), out.condition(a), x.size() * sizeof(float)));
  }

  // Misuse: out of range, too small, not requested.
  const uint32_t n = trajrt_predictor_num_agents(predictor);
  EXPECT_EQ(trajrt_predictor_get_most_likely(predictor, n, path.data(), path.size()), TRAJRT_INVALID_ARGUMENT);
  EXPECT_NE(std::string(trajrt_predictor_last_error(predictor)).find("out of range"), std::string::npos);
  EXPECT_EQ(trajrt_predictor_get_most_likely(predictor, 0, path.data(), path.size() - 1), TRAJRT_INVALID_ARGUMENT);
  EXPECT_EQ(trajrt_predictor_get_most_likely(predictor, 0, nullptr, path.size()), TRAJRT_INVALID_ARGUMENT);
  EXPECT_EQ(trajrt_predictor_get_mode(predictor, 0, K, path.data(), path.size()), TRAJRT_INVALID_ARGUMENT);
  EXPECT_EQ(trajrt_predictor_get_sample(predictor, 0, 5, path.data(), path.size()), TRAJRT_INVALID_ARGUMENT);
  EXPECT_EQ(trajrt_predictor_get_full_distribution(predictor, 0, PH, mix.data(), mix.size()), TRAJRT_INVALID_ARGUMENT);
  ASSERT_EQ(trajrt_predict(predictor, &scene, 137, nullptr), TRAJRT_OK);  // defaults: most likely only
  EXPECT_EQ(trajrt_predictor_get_mode(predictor, 0, 0, path.data(), path.size()), TRAJRT_INVALID_ARGUMENT);
  EXPECT_NE(std::string(trajrt_predictor_last_error(predictor)).find("all_modes"), std::string::npos);
  EXPECT_EQ(trajrt_predictor_get_most_likely(predictor, 0, path.data(), path.size()), TRAJRT_OK);

  // only_agents: just the first predicted agent.
  const uint32_t only[] = {static_cast<uint32_t>(out.agent(0).scene_index)};
  request = trajrt_predict_request_default();
  request.only_agents = only;
  request.num_only_agents = 1;
  ASSERT_EQ(trajrt_predict(predictor, &scene, 137, &request), TRAJRT_OK);
  EXPECT_EQ(trajrt_predictor_num_agents(predictor), 1u);

  // A bad scene is an error with a message; the predictor stays usable.
  std::vector<double> bad(eth.agents[0].states);
  bad[0] = std::nan("");
  std::vector<trajrt_agent_track> bad_tracks = tracks;
  bad_tracks[0].states = bad.data();
  for (auto& t : bad_tracks) t.first_timestep = 0;
  bad_tracks[0].num_steps = static_cast<int32_t>(bad.size() / 6);
  const trajrt_scene bad_scene{eth.dt, bad_tracks.data(), 1, nullptr};
  EXPECT_NE(trajrt_predict(predictor, &bad_scene, 0, nullptr), TRAJRT_OK);
  EXPECT_STRNE(trajrt_predictor_last_error(predictor), "");
  EXPECT_EQ(trajrt_predictor_num_agents(predictor), 0u);
  trajrt_scene too_many = scene;
  too_many.num_agents = options.max_agents + 1;
  EXPECT_EQ(trajrt_predict(predictor, &too_many, 137, nullptr), TRAJRT_CAPACITY_EXCEEDED);
  EXPECT_EQ(trajrt_predict(predictor, nullptr, 137, nullptr), TRAJRT_INVALID_ARGUMENT);
  trajrt_agent_track null_id = tracks[0];
  null_id.id = nullptr;
  const trajrt_scene null_scene{eth.dt, &null_id, 1, nullptr};
  EXPECT_EQ(trajrt_predict(predictor, &null_scene, 137, nullptr), TRAJRT_INVALID_ARGUMENT);
  ASSERT_EQ(trajrt_predict(predictor, &scene, 137, nullptr), TRAJRT_OK);
  EXPECT_EQ(trajrt_predictor_num_agents(predictor), out.num_agents());
  trajrt_predictor_destroy(predictor);
}

}  // namespace
