// Hostile or impossible scenes get a clear error status, never a crash, and
// the predictor stays usable: the next good call returns the same result as
// before the bad one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "../graph/test_files.h"
#include "test_scenes.h"
#include "trajrt/predictor.h"
#include "trajrt/scene_inputs.h"

namespace trajrt {
namespace {

constexpr int kT = 137;

class PredictorInputErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    auto m = Model::load(testing::model_path("eth_vel"));
    ASSERT_TRUE(m.ok()) << m.status();
    model_ = *m;
    scene_ = testing::eth_scene();
    ASSERT_FALSE(scene_.agents.empty());
    options_.max_agents = 512;
    options_.max_neighbors = 64;
    options_.max_samples = 10;
    auto p = Predictor::create(model_, options_);
    ASSERT_TRUE(p.ok()) << p.status();
    predictor_ = std::move(p).value();
    out_ = predictor_->make_prediction();
    request_.all_modes = true;
    ASSERT_TRUE(predictor_->predict(scene_.scene(), kT, request_, out_).ok());
    ASSERT_GT(out_.num_agents(), 0u);
    baseline_.assign(out_.most_likely(0), out_.most_likely(0) + out_.horizon() * 2 * out_.num_agents());
  }

  // A bad call leaves the predictor as good as new.
  void ExpectStillCorrect() {
    Status s = predictor_->predict(scene_.scene(), kT, request_, out_);
    ASSERT_TRUE(s.ok()) << s;
    ASSERT_EQ(out_.horizon() * 2 * out_.num_agents(), static_cast<int>(baseline_.size()));
    EXPECT_EQ(std::memcmp(out_.most_likely(0), baseline_.data(), baseline_.size() * sizeof(float)), 0);
  }

  Status PredictWith(const std::vector<AgentTrack>& tracks, int t = kT, double dt = 0.4) {
    Scene s{dt, tracks.data(), tracks.size()};
    return predictor_->predict(s, t, request_, out_);
  }

  std::vector<AgentTrack> Tracks() const {
    Scene s = scene_.scene();
    return std::vector<AgentTrack>(s.agents, s.agents + s.num_agents);
  }

  // Indices of agents present at kT (their states are read by a prediction at kT).
  std::vector<size_t> PresentAtT() const {
    std::vector<size_t> out;
    auto tracks = Tracks();
    for (size_t i = 0; i < tracks.size(); ++i)
      if (SceneInputs::present(tracks[i], kT)) out.push_back(i);
    return out;
  }

  std::shared_ptr<const Model> model_;
  data::OwnedScene scene_;
  PredictorOptions options_;
  std::unique_ptr<Predictor> predictor_;
  Prediction out_;
  PredictRequest request_;
  std::vector<float> baseline_;
};

TEST_F(PredictorInputErrors, NanOrInfiniteState) {
  const size_t victim = PresentAtT().at(1);
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    auto tracks = Tracks();
    AgentTrack& a = tracks[victim];
    std::vector<double> states(a.states, a.states + a.num_steps * 6);
    states[static_cast<size_t>(kT - a.first_timestep) * 6 + 2] = bad;  // its velocity at t
    a.states = states.data();
    Status s = PredictWith(tracks);
    EXPECT_EQ(s.code(), StatusCode::invalid_argument);
    EXPECT_NE(s.message().find("non-finite"), std::string::npos) << s;
    EXPECT_EQ(out_.num_agents(), 0u);
    ExpectStillCorrect();
  }
}

TEST_F(PredictorInputErrors, UnknownAgentType) {
  auto tracks = Tracks();
  tracks[0].type = "BICYCLE";
  Status s = PredictWith(tracks);
  EXPECT_EQ(s.code(), StatusCode::invalid_argument);
  EXPECT_NE(s.message().find("BICYCLE"), std::string::npos) << s;
  ExpectStillCorrect();
}

TEST_F(PredictorInputErrors, WrongStateSize) {
  auto tracks = Tracks();
  tracks[1].state_dim = 4;
  Status s = PredictWith(tracks);
  EXPECT_EQ(s.code(), StatusCode::invalid_argument);
  EXPECT_NE(s.message().find("state dims"), std::string::npos) << s;
  ExpectStillCorrect();
}

TEST_F(PredictorInputErrors, NanOutsideTheReadWindowIsNotInspected) {
  // Documented behaviour: rows a prediction at t cannot read are not checked (the scene
  // can be a long log); the prediction is the same as with clean data.
  auto tracks = Tracks();
  std::vector<double> states(tracks[0].states, tracks[0].states + tracks[0].num_steps * 6);
  ASSERT_LT(tracks[0].first_timestep + tracks[0].num_steps, kT - 20);
  states[0] = std::numeric_limits<double>::quiet_NaN();
  tracks[0].states = states.data();
  Status s = PredictWith(tracks);
  EXPECT_TRUE(s.ok()) << s;
  EXPECT_EQ(std::memcmp(out_.most_likely(0), baseline_.data(), baseline_.size() * sizeof(float)), 0);
}

TEST_F(PredictorInputErrors, DuplicateIds) {
  auto tracks = Tracks();
  const auto present = PresentAtT();
  tracks[present.at(2)].id = tracks[present.at(0)].id;
  Status s = PredictWith(tracks);
  EXPECT_EQ(s.code(), StatusCode::invalid_argument);
  EXPECT_NE(s.message().find("twice"), std::string::npos) << s;
  ExpectStillCorrect();
}

TEST_F(PredictorInputErrors, DtMismatchIsAWarningNotAnError) {
  // Predicted (the CLI and Python warn: tests/data/scene_model_check_test.cpp), at the model's dt.
  Status s = PredictWith(Tracks(), kT, 0.5);
  EXPECT_TRUE(s.ok()) << s;
  ExpectStillCorrect();
}

TEST_F(PredictorInputErrors, TooManyAgentsNamesTheLimit) {
  PredictorOptions small = options_;
  small.max_agents = 10;
  auto p = Predictor::create(model_, small);
  ASSERT_TRUE(p.ok()) << p.status();
  Prediction out = (*p)->make_prediction();
  Status s = (*p)->predict(scene_.scene(), kT, request_, out);
  EXPECT_EQ(s.code(), StatusCode::capacity_exceeded);
  EXPECT_NE(s.message().find("max_agents = 10"), std::string::npos) << s;
  // The same small predictor still runs a scene that fits.
  auto tracks = Tracks();
  std::vector<AgentTrack> few;
  for (const AgentTrack& a : tracks)
    if (SceneInputs::present(a, kT) && few.size() < 10) few.push_back(a);
  Scene fits{0.4, few.data(), few.size()};
  EXPECT_TRUE((*p)->predict(fits, kT, request_, out).ok());
  EXPECT_GT(out.num_agents(), 0u);
}

TEST_F(PredictorInputErrors, TooManyNeighborsNamesTheLimit) {
  // Pile agents onto one spot so each has many neighbours.
  std::vector<data::OwnedAgent> crowd;
  for (int i = 0; i < 20; ++i) {
    data::OwnedAgent a;
    a.id = "c" + std::to_string(i);
    a.type = "PEDESTRIAN";
    a.first_timestep = 0;
    a.state_dim = 6;
    for (int t = 0; t < 10; ++t)
      for (double v : {0.1 * i, 0.05 * t, 0.0, 0.1, 0.0, 0.0}) a.states.push_back(v);
    crowd.push_back(std::move(a));
  }
  data::OwnedScene s;
  s.dt = 0.4;
  s.agents = std::move(crowd);
  s.rebuild_tracks();
  PredictorOptions o = options_;
  o.max_neighbors = 5;
  auto p = Predictor::create(model_, o);
  ASSERT_TRUE(p.ok());
  Prediction out = (*p)->make_prediction();
  Status st = (*p)->predict(s.scene(), 8, request_, out);
  EXPECT_EQ(st.code(), StatusCode::capacity_exceeded);
  EXPECT_NE(st.message().find("max_neighbors = 5"), std::string::npos) << st;
  EXPECT_TRUE((*p)->predict(scene_.scene(), kT, request_, out).ok());
}

TEST_F(PredictorInputErrors, TooManySamples) {
  PredictRequest r = request_;
  r.num_samples = 11;
  Status s = predictor_->predict(scene_.scene(), kT, r, out_);
  EXPECT_EQ(s.code(), StatusCode::capacity_exceeded);
  EXPECT_NE(s.message().find("max_samples = 10"), std::string::npos) << s;
  ExpectStillCorrect();
}

TEST_F(PredictorInputErrors, ForeignPredictionBuffers) {
  Prediction wrong(4, 25, 12, 0, 64);
  Status s = predictor_->predict(scene_.scene(), kT, request_, wrong);
  EXPECT_EQ(s.code(), StatusCode::invalid_argument);
  ExpectStillCorrect();
}

TEST_F(PredictorInputErrors, TimestepWithNobodyPresentGivesNoAgents) {
  Status s = predictor_->predict(scene_.scene(), 100000, request_, out_);
  EXPECT_TRUE(s.ok()) << s;
  EXPECT_EQ(out_.num_agents(), 0u);
  ExpectStillCorrect();
}

TEST_F(PredictorInputErrors, InvalidOptionsAreRefused) {
  PredictorOptions o = options_;
  o.max_agents = 0;
  EXPECT_EQ(Predictor::create(model_, o).status().code(), StatusCode::invalid_argument);
  o = options_;
  o.decoder_tile_rows = 0;
  EXPECT_EQ(Predictor::create(model_, o).status().code(), StatusCode::invalid_argument);
}

}  // namespace
}  // namespace trajrt
