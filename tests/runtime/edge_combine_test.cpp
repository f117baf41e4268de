// The mean edge-state combine (ped_mean of goldens_config): neighbours' states are averaged
// and the dynamic-edge mask is min(1, mean of their edge scaling). A node without neighbours
// is NaN in the original; trajrt defines it as the sum rule does (mask 0, one zero block),
// its one deliberate departure (README, "Departures from the original").
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "../graph/test_files.h"
#include "trajrt/predictor.h"
#include "trajrt/scene_inputs.h"

namespace trajrt {
namespace {

constexpr int kSteps = 10, kT = 9;

// Walkers at constant velocity: 0, 1 and 2 within the 3 m radius of each other, 3 far away.
struct WalkerScene {
  std::vector<std::vector<double>> states;
  std::vector<std::string> ids;
  std::vector<AgentTrack> tracks;
  WalkerScene() {
    const double start[4][2] = {{0, 0}, {1, 0}, {0, 1.5}, {50, 50}};
    for (int a = 0; a < 4; ++a) {
      std::vector<double> s;
      for (int t = 0; t < kSteps; ++t) {
        const double vx = 0.5 + 0.1 * a, vy = 0.05 * a;
        for (double v : {start[a][0] + vx * 0.4 * t, start[a][1] + vy * 0.4 * t, vx, vy, 0.0, 0.0}) s.push_back(v);
      }
      states.push_back(std::move(s));
      ids.push_back(std::to_string(a));
    }
    for (int a = 0; a < 4; ++a) {
      AgentTrack tr;
      tr.id = ids[a];
      tr.type = "PEDESTRIAN";
      tr.num_steps = kSteps;
      tr.states = states[a].data();
      tr.state_dim = 6;
      tracks.push_back(tr);
    }
  }
  Scene scene() const { return Scene{0.4, tracks.data(), tracks.size(), nullptr}; }
};

class MeanCombine : public ::testing::Test {
 protected:
  void SetUp() override {
    auto m = Model::load(testing::model_path("ped_mean"));
    ASSERT_TRUE(m.ok()) << m.status();
    model_ = std::move(m).value();
    ASSERT_EQ(model_->hyperparameters.edge_state_combine, EdgeStateCombine::Mean);
    inputs_ = std::make_unique<SceneInputs>(*model_);
    T_ = inputs_->history_steps();
  }
  // Encoder inputs of `node` at kT: the combined neighbour block [T, 6] and the mask.
  void encode(size_t node, std::vector<float>& block, float& mask) const {
    const Scene s = scene_.scene();
    const int type_of[4] = {0, 0, 0, 0};
    std::vector<float> history(static_cast<size_t>(T_) * 6), scratch(static_cast<size_t>(T_) * 6);
    block.assign(static_cast<size_t>(T_) * 6, -1.f);
    float* edges[1] = {block.data()};
    ASSERT_TRUE(inputs_->encoder_inputs(s, type_of, node, 0, kT, 8, history.data(), edges, &mask, scratch.data()).ok());
  }

  std::shared_ptr<const Model> model_;
  std::unique_ptr<SceneInputs> inputs_;
  WalkerScene scene_;
  int T_ = 0;
};

TEST_F(MeanCombine, AveragesTheNeighboursAndTheirScaling) {
  const Scene s = scene_.scene();
  const int type_of[4] = {0, 0, 0, 0};
  std::vector<float> block, one(static_cast<size_t>(T_) * 6), two(static_cast<size_t>(T_) * 6);
  float mask = 0;
  encode(0, block, mask);
  inputs_->neighbor_history(s.agents[0], s.agents[1], 0, 0, kT, one.data());
  inputs_->neighbor_history(s.agents[0], s.agents[2], 0, 0, kT, two.data());
  for (size_t k = 0; k < block.size(); ++k) EXPECT_FLOAT_EQ(block[k], (one[k] + two[k]) / 2) << k;
  const float s1 = inputs_->edge_scaling(s, type_of, 0, 1, kT), s2 = inputs_->edge_scaling(s, type_of, 0, 2, kT);
  ASSERT_GT(s1, 0.01f);
  ASSERT_GT(s2, 0.01f);
  EXPECT_FLOAT_EQ(mask, std::min(1.f, (s1 + s2) / 2));
}

TEST_F(MeanCombine, NodeWithoutNeighboursIsTheSumRule) {
  std::vector<float> block;
  float mask = -1;
  encode(3, block, mask);
  EXPECT_EQ(mask, 0.f);
  for (float v : block) EXPECT_EQ(v, 0.f);

  PredictorOptions po;
  po.max_agents = 4;
  po.max_samples = 0;
  auto predictor = Predictor::create(model_, po);
  ASSERT_TRUE(predictor.ok()) << predictor.status();
  Prediction out = (*predictor)->make_prediction();
  PredictRequest request;
  ASSERT_TRUE((*predictor)->predict(scene_.scene(), kT, request, out).ok());
  ASSERT_EQ(out.num_agents(), 4u);
  for (size_t a = 0; a < out.num_agents(); ++a) {
    for (int k = 0; k < out.num_modes(); ++k) EXPECT_TRUE(std::isfinite(out.pz(a)[k])) << a;
    for (int k = 0; k < out.horizon() * 2; ++k) EXPECT_TRUE(std::isfinite(out.most_likely(a)[k])) << a;
  }
}

}  // namespace
}  // namespace trajrt
