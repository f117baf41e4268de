// Hostile scenes (beyond tests/runtime/predictor_input_errors_test.cpp): each gets a
// clear error or a defined behaviour (docs/robustness.md), and the very predictor
// that saw it still matches the original's goldens and a clean predictor bit for bit.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <set>

#include "../graph/test_files.h"
#include "../runtime/online_stream.h"
#include "../runtime/test_scenes.h"
#include "eth_ucy_reader.h"
#include "golden_file.h"
#include "hardening_util.h"
#include "json_scene_reader.h"
#include "trajrt/online_predictor.h"
#include "trajrt/predictor.h"
#include "trajrt/scene_inputs.h"

namespace trajrt {
namespace {

constexpr int kT = 137;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string golden_path(const std::string& model, const std::string& file) {
  return std::string(TRAJRT_SHARED_DIR) + "/trajectron/goldens/" + model + "/" + file + ".json";
}

// An owned copy of a scene's agents, to damage freely.
struct Copy {
  std::vector<std::vector<double>> states;
  std::vector<std::string> ids;
  std::vector<AgentTrack> tracks;
  explicit Copy(const Scene& s) : states(s.num_agents), ids(s.num_agents), tracks(s.agents, s.agents + s.num_agents) {
    for (size_t i = 0; i < s.num_agents; ++i) {
      const AgentTrack& a = s.agents[i];
      states[i].assign(a.states, a.states + static_cast<size_t>(a.num_steps) * static_cast<size_t>(a.state_dim));
      ids[i] = std::string(a.id);
      tracks[i].states = states[i].data();
      tracks[i].id = ids[i];
    }
  }
  double& at(size_t agent, int t, int d) {
    const AgentTrack& a = tracks[agent];
    return states[agent][static_cast<size_t>(t - a.first_timestep) * static_cast<size_t>(a.state_dim) +
                         static_cast<size_t>(d)];
  }
  Scene scene(double dt = 0.4, const SceneMap* map = nullptr) const {
    return Scene{dt, tracks.data(), tracks.size(), map};
  }
};

// ---------------------------------------------------------------- pedestrians (eth_vel)

class HostileScenes : public ::testing::Test {
 protected:
  void SetUp() override {
    auto m = Model::load(testing::model_path("eth_vel"));
    ASSERT_TRUE(m.ok()) << m.status();
    model_ = *m;
    scene_ = testing::eth_scene();
    ASSERT_FALSE(scene_.agents.empty());
    auto g = golden::GoldenFile::load(golden_path("eth_vel", "eth_test_biwi_eth"));
    ASSERT_TRUE(g.ok()) << g.status();
    golden_ = std::make_unique<golden::GoldenFile>(std::move(g).value());
    options_.max_agents = 512;
    options_.max_neighbors = 64;
    options_.max_samples = 20;
    for (auto* p : {&victim_, &clean_}) {
      auto r = Predictor::create(model_, options_);
      ASSERT_TRUE(r.ok()) << r.status();
      *p = std::move(r).value();
    }
    out_ = victim_->make_prediction();
    clean_out_ = clean_->make_prediction();
  }

  Status Predict(const Scene& s, int t = kT) { return victim_->predict(s, t, testing::full_request(), out_); }

  // The victim, after whatever it was fed, equals a clean predictor bit for bit on the
  // ETH scene (every output, seeded samples) and the original's golden ml paths.
  void ExpectRecovered() {
    const PredictRequest req = testing::full_request();
    for (int t : {kT, 210}) {
      ASSERT_TRUE(victim_->predict(scene_.scene(), t, req, out_).ok());
      ASSERT_TRUE(clean_->predict(scene_.scene(), t, req, clean_out_).ok());
      ASSERT_GT(out_.num_agents(), 0u);
      EXPECT_EQ(testing::output_bytes(out_, req), testing::output_bytes(clean_out_, req)) << "t = " << t;
    }
    const auto tracks = golden_->tracks();
    const Scene gs = golden_->scene(tracks);
    std::set<int> ts;
    for (const auto& c : golden_->cases) ts.insert(c.t);
    size_t checked = 0;
    for (int t : ts) {
      PredictRequest ml;
      ASSERT_TRUE(victim_->predict(gs, t, ml, out_).ok());
      std::map<std::string, size_t> by_id;
      for (size_t a = 0; a < out_.num_agents(); ++a) by_id[std::string(gs.agents[out_.agent(a).scene_index].id)] = a;
      for (const auto& c : golden_->cases) {
        if (c.t != t) continue;
        auto it = by_id.find(c.node_id);
        ASSERT_NE(it, by_id.end()) << c.node_id << " at " << t;
        const float* path = out_.most_likely(it->second);
        for (size_t i = 0; i < c.ml.data.size(); ++i) EXPECT_NEAR(path[i], c.ml.data[i], 1e-5) << c.node_id;
        ++checked;
      }
    }
    EXPECT_EQ(checked, golden_->cases.size());
  }

  std::vector<size_t> PresentAt(const Scene& s, int t) const {
    std::vector<size_t> v;
    for (size_t i = 0; i < s.num_agents; ++i)
      if (SceneInputs::present(s.agents[i], t)) v.push_back(i);
    return v;
  }

  std::shared_ptr<const Model> model_;
  data::OwnedScene scene_;
  std::unique_ptr<golden::GoldenFile> golden_;
  PredictorOptions options_;
  std::unique_ptr<Predictor> victim_, clean_;
  Prediction out_, clean_out_;
};

TEST_F(HostileScenes, NonFiniteStatesAnywhereInTheReadWindow) {
  const auto present = PresentAt(scene_.scene(), kT);
  ASSERT_GE(present.size(), 3u);
  struct Case {
    int dt;
    int dim;
    double value;
  };
  for (Case c : {Case{0, 0, kNaN}, Case{0, 1, kInf}, Case{-3, 4, -kInf}, Case{0, 5, kNaN}}) {
    Copy copy(scene_.scene());
    const size_t victim = present[1];
    const AgentTrack& a = copy.tracks[victim];
    const int t = std::max(a.first_timestep, kT + c.dt);
    copy.at(victim, t, c.dim) = c.value;
    Status s = Predict(copy.scene());
    EXPECT_EQ(s.code(), StatusCode::invalid_argument) << s;
    EXPECT_NE(s.message().find("non-finite"), std::string::npos) << s;
    EXPECT_EQ(out_.num_agents(), 0u);
  }
  ExpectRecovered();
}

TEST_F(HostileScenes, SingleObservationAgentIsNotPredictedButHarmless) {
  // An agent seen once (first_timestep = t) has no history step: the released models'
  // minimum_history_length is 1, so it is not predicted (as the original); it is still a
  // neighbour of the agents near it. Seen twice it is predicted.
  ASSERT_EQ(model_->hyperparameters.minimum_history_length, 1);
  const PredictRequest req = testing::full_request();
  ASSERT_TRUE(clean_->predict(scene_.scene(), kT, req, clean_out_).ok());
  Copy copy(scene_.scene());
  const std::vector<double> rows = {500.0, 500.0, 1.0, 0.5, 0.0, 0.0, 500.4, 500.2, 1.0, 0.5, 0.0, 0.0};
  copy.tracks.push_back(AgentTrack{"solo", "PEDESTRIAN", kT, 1, rows.data() + 6, 6});
  ASSERT_TRUE(victim_->predict(copy.scene(), kT, req, out_).ok());
  // Far from everyone: the others bit for bit as without it, and it is not predicted.
  EXPECT_EQ(testing::output_bytes(out_, req), testing::output_bytes(clean_out_, req));
  // Two observations: predicted, starting near its position.
  copy.tracks.back() = AgentTrack{"solo", "PEDESTRIAN", kT - 1, 2, rows.data(), 6};
  ASSERT_TRUE(victim_->predict(copy.scene(), kT, req, out_).ok());
  ASSERT_EQ(out_.num_agents(), clean_out_.num_agents() + 1);
  bool found = false;
  for (size_t a = 0; a < out_.num_agents(); ++a)
    if (out_.agent(a).scene_index == copy.tracks.size() - 1) {
      found = true;
      for (int i = 0; i < out_.horizon() * 2; ++i) EXPECT_TRUE(std::isfinite(out_.most_likely(a)[i]));
      EXPECT_NEAR(out_.most_likely(a)[0], 500.4, 2.0);
    }
  EXPECT_TRUE(found);
  // One observation right next to a predicted agent (a brand-new neighbour): runs, finite.
  const size_t near = PresentAt(scene_.scene(), kT)[0];
  const double* p = copy.tracks[near].states + static_cast<size_t>(kT - copy.tracks[near].first_timestep) * 6;
  const std::vector<double> beside = {p[0] + 0.3, p[1], 0.0, 0.0, 0.0, 0.0};
  copy.tracks.back() = AgentTrack{"solo", "PEDESTRIAN", kT, 1, beside.data(), 6};
  ASSERT_TRUE(victim_->predict(copy.scene(), kT, req, out_).ok());
  EXPECT_EQ(out_.num_agents(), clean_out_.num_agents());
  for (size_t a = 0; a < out_.num_agents(); ++a)
    for (int i = 0; i < out_.horizon() * 2; ++i) ASSERT_TRUE(std::isfinite(out_.most_likely(a)[i]));
  ExpectRecovered();
}

TEST_F(HostileScenes, DuplicateIdsAmongReadAgentsAreRefused) {
  const auto present = PresentAt(scene_.scene(), kT);
  Copy copy(scene_.scene());
  copy.ids[present[2]] = copy.ids[present[0]];
  copy.tracks[present[2]].id = copy.ids[present[2]];
  Status s = Predict(copy.scene());
  EXPECT_EQ(s.code(), StatusCode::invalid_argument) << s;
  EXPECT_NE(s.message().find("twice"), std::string::npos) << s;
  // An id given to an agent that is present and one a prediction at t does not read
  // (gone long before): documented as not inspected, like NaN outside the read window.
  Copy far(scene_.scene());
  size_t old = far.tracks.size();
  for (size_t i = 0; i < far.tracks.size(); ++i)
    if (far.tracks[i].first_timestep + far.tracks[i].num_steps < kT - 30) old = i;
  ASSERT_LT(old, far.tracks.size());
  far.ids[old] = far.ids[present[0]];
  far.tracks[old].id = far.ids[old];
  EXPECT_TRUE(Predict(far.scene()).ok());
  // Checked over the whole scene (t = kWholeScene) it is refused.
  int type_of[512];
  size_t id_order[512];
  int robot = -1;
  SceneInputs inputs(*model_);
  EXPECT_FALSE(inputs.resolve(far.scene(), options_, SceneInputs::kWholeScene, type_of, id_order, robot).ok());
  ExpectRecovered();
}

TEST_F(HostileScenes, GapsAreRefusedByBothReaders) {
  // Raw tracker file: track 2 at frames 0, 10, 30 (timestep 2 missing).
  const std::string path = ::testing::TempDir() + "/trajrt_gap_" + std::to_string(getpid()) + ".txt";
  {
    std::ofstream f(path);
    f << "0 1 1.0 1.0\n0 2 2.0 2.0\n10 1 1.4 1.0\n10 2 2.4 2.0\n20 1 1.8 1.0\n30 1 2.2 1.0\n30 2 3.2 2.0\n";
  }
  auto raw = data::read_eth_ucy(path, data::Derivative::central);
  std::remove(path.c_str());
  ASSERT_FALSE(raw.ok());
  EXPECT_EQ(raw.status().code(), StatusCode::invalid_argument);
  EXPECT_NE(raw.status().message().find("track 2 is not contiguous at frame 30"), std::string::npos) << raw.status();
  // JSON: rows are contiguous by construction; a gap can only be written as the same id
  // twice (two segments), which is refused.
  auto json = data::parse_json_scene(
      R"({"dt": 0.4, "agents": [
           {"id": "7", "type": "PEDESTRIAN", "first_timestep": 0, "states": [[0,0,0,0,0,0],[1,0,0,0,0,0]]},
           {"id": "7", "type": "PEDESTRIAN", "first_timestep": 3, "states": [[3,0,0,0,0,0]]}]})",
      ".", "gap.json");
  ASSERT_FALSE(json.ok());
  EXPECT_NE(json.status().message().find("agents[1].id: duplicate id '7'"), std::string::npos) << json.status();
  ExpectRecovered();
}

TEST_F(HostileScenes, TooManyAgentsOrNeighboursThenRecovers) {
  PredictorOptions small = options_;
  small.max_agents = 8;
  small.max_neighbors = 2;
  auto p = Predictor::create(model_, small);
  ASSERT_TRUE(p.ok()) << p.status();
  Prediction out = (*p)->make_prediction();
  const PredictRequest req = testing::full_request();
  Status s = (*p)->predict(scene_.scene(), kT, req, out);
  EXPECT_EQ(s.code(), StatusCode::capacity_exceeded) << s;
  EXPECT_NE(s.message().find("max_agents = 8"), std::string::npos) << s;
  // Eight agents standing together: each has 7 neighbours > 2.
  data::OwnedScene crowd;
  crowd.dt = 0.4;
  for (int i = 0; i < 8; ++i) {
    data::OwnedAgent a;
    a.id = "c" + std::to_string(i);
    a.type = "PEDESTRIAN";
    a.state_dim = 6;
    for (int t = 0; t < 9; ++t)
      for (double v : {0.3 * i, 0.1 * t, 0.0, 0.25, 0.0, 0.0}) a.states.push_back(v);
    crowd.agents.push_back(std::move(a));
  }
  crowd.rebuild_tracks();
  s = (*p)->predict(crowd.scene(), 8, req, out);
  EXPECT_EQ(s.code(), StatusCode::capacity_exceeded) << s;
  EXPECT_NE(s.message().find("max_neighbors = 2"), std::string::npos) << s;
  // The same small predictor: two agents that fit, equal to the big clean one bit for bit.
  crowd.agents.resize(2);
  crowd.rebuild_tracks();
  ASSERT_TRUE((*p)->predict(crowd.scene(), 8, req, out).ok());
  ASSERT_TRUE(clean_->predict(crowd.scene(), 8, req, clean_out_).ok());
  EXPECT_EQ(testing::output_bytes(out, req), testing::output_bytes(clean_out_, req));
  ExpectRecovered();
}

TEST_F(HostileScenes, UnknownAgentTypeIsRefusedEvenWhenNotPredicted) {
  Copy copy(scene_.scene());
  const auto present = PresentAt(scene_.scene(), kT);
  copy.tracks[present[0]].type = "UNICORN";
  Status s = Predict(copy.scene());
  EXPECT_EQ(s.code(), StatusCode::invalid_argument);
  EXPECT_NE(s.message().find("UNICORN"), std::string::npos) << s;
  copy.tracks[present[0]].type = "";
  EXPECT_EQ(Predict(copy.scene()).code(), StatusCode::invalid_argument);
  ExpectRecovered();
}

// Every agent of `scene` moved by (shift, shift).
Copy shifted(const Scene& scene, double shift) {
  Copy copy(scene);
  for (size_t i = 0; i < copy.tracks.size(); ++i)
    for (int t = 0; t < copy.tracks[i].num_steps; ++t) {
      copy.at(i, copy.tracks[i].first_timestep + t, 0) += shift;
      copy.at(i, copy.tracks[i].first_timestep + t, 1) += shift;
    }
  return copy;
}

// Largest |ml - shift - reference ml| and |p(z|x) - reference|; every value finite.
std::pair<double, double> shift_error(const Prediction& out, const Prediction& ref, double shift) {
  double worst = 0, worst_pz = 0;
  EXPECT_EQ(out.num_agents(), ref.num_agents());
  for (size_t a = 0; a < std::min(out.num_agents(), ref.num_agents()); ++a) {
    for (int k = 0; k < out.num_modes(); ++k)
      worst_pz = std::max(worst_pz, static_cast<double>(std::fabs(out.pz(a)[k] - ref.pz(a)[k])));
    for (int i = 0; i < out.horizon() * 2; ++i) {
      EXPECT_TRUE(std::isfinite(out.most_likely(a)[i]));
      worst = std::max(worst, std::fabs(out.most_likely(a)[i] - shift - ref.most_likely(a)[i]));
    }
  }
  return {worst, worst_pz};
}

TEST_F(HostileScenes, ExtremeCoordinates) {
  const PredictRequest req = testing::full_request();
  // (1) Agents observed over the whole history window: inputs are relative to each
  // agent's own state, so moving the scene by 1e6 m changes the prediction only by
  // float32 rounding of the world-frame outputs (ulp 0.0625 m at 1e6 m).
  data::OwnedScene crowd;
  crowd.dt = 0.4;
  for (int i = 0; i < 6; ++i) {
    data::OwnedAgent a;
    a.id = "w" + std::to_string(i);
    a.type = "PEDESTRIAN";
    a.state_dim = 6;
    for (int t = 0; t < 10; ++t)
      for (double v : {0.8 * i + 0.4 * t, 0.5 * (i % 2) + 0.05 * t * i, 1.0, 0.05 * i, 0.0, 0.0}) a.states.push_back(v);
    crowd.agents.push_back(std::move(a));
  }
  crowd.rebuild_tracks();
  ASSERT_TRUE(clean_->predict(crowd.scene(), 9, req, clean_out_).ok());
  ASSERT_EQ(clean_out_.num_agents(), 6u);
  for (double shift : {1e6, -1e6}) {
    Copy far = shifted(crowd.scene(), shift);
    ASSERT_TRUE(victim_->predict(far.scene(), 9, req, out_).ok());
    auto [worst, worst_pz] = shift_error(out_, clean_out_, shift);
    EXPECT_LT(worst, 0.2) << shift;
    EXPECT_LT(worst_pz, 1e-3) << shift;
    std::printf("fully observed crowd moved %g m: worst ml difference %.3g m, p(z|x) %.3g\n", shift, worst, worst_pz);
  }
  // (2) The ETH scene: neighbours' missing history steps are filled with 0 in world
  // units before standardizing (as the original), so the prediction depends on where the
  // scene's origin is: moved by >= 1e3 m it differs by up to ~0.4 m (docs/robustness.md).
  // Defined behaviour, not an error: accepted, finite, bounded.
  ASSERT_TRUE(clean_->predict(scene_.scene(), kT, req, clean_out_).ok());
  for (double shift : {1.0, 1e3, 1e6, -1e6}) {
    Copy far = shifted(scene_.scene(), shift);
    ASSERT_TRUE(victim_->predict(far.scene(), kT, req, out_).ok());
    auto [worst, worst_pz] = shift_error(out_, clean_out_, shift);
    EXPECT_LT(worst, std::fabs(shift) < 10 ? 0.01 : 1.0) << shift;
    std::printf("ETH scene moved %g m: worst ml difference %.3g m, p(z|x) %.3g\n", shift, worst, worst_pz);
  }
  // Far beyond float range (1e300 m): accepted (finite doubles); every path is
  // non-finite or huge, nothing crashes, and the predictor recovers.
  Copy copy(scene_.scene());
  const size_t v = PresentAt(scene_.scene(), kT)[0];
  for (int t = 0; t < copy.tracks[v].num_steps; ++t) copy.at(v, copy.tracks[v].first_timestep + t, 0) = 1e300;
  EXPECT_TRUE(Predict(copy.scene()).ok());
  ExpectRecovered();
}

// ---------------------------------------------------------------- maps (int_ee_me)

TEST(HostileMaps, WrongSizeOrMissingMapIsRefusedAndThePredictorRecovers) {
  auto model = Model::load(testing::model_path("int_ee_me"));
  ASSERT_TRUE(model.ok()) << model.status();
  auto g = golden::GoldenFile::load(golden_path("int_ee_me", "synA_intersection"));
  ASSERT_TRUE(g.ok()) << g.status();
  ASSERT_TRUE(g->has_map);
  PredictorOptions o;
  o.max_samples = 5;
  auto victim = Predictor::create(*model, o), clean = Predictor::create(*model, o);
  ASSERT_TRUE(victim.ok() && clean.ok());
  Prediction out = (*victim)->make_prediction(), clean_out = (*clean)->make_prediction();
  const auto tracks = g->tracks();
  const Scene good = g->scene(tracks);
  const int t = g->cases.at(0).t;
  const PredictRequest req = testing::full_request(5);

  SceneMap wrong = g->map;
  wrong.channels = 1;  // the model's map encoder reads 3 layers
  Scene bad = good;
  bad.map = &wrong;
  Status s = (*victim)->predict(bad, t, req, out);
  EXPECT_EQ(s.code(), StatusCode::invalid_argument) << s;
  EXPECT_NE(s.message().find("1 layers"), std::string::npos) << s;
  wrong = g->map;
  wrong.size_x = 0;
  EXPECT_EQ((*victim)->predict(bad, t, req, out).code(), StatusCode::invalid_argument);
  wrong = g->map;
  wrong.homography[0][0] = kNaN;
  s = (*victim)->predict(bad, t, req, out);
  EXPECT_NE(s.message().find("non-finite homography"), std::string::npos) << s;
  bad.map = nullptr;
  s = (*victim)->predict(bad, t, req, out);
  EXPECT_NE(s.message().find("map missing"), std::string::npos) << s;
  // A smaller raster with the right layer count is a valid map: off-map pixels read 0.
  wrong = g->map;
  wrong.size_x = 3;
  wrong.size_y = 3;
  bad.map = &wrong;
  EXPECT_TRUE((*victim)->predict(bad, t, req, out).ok());
  // Extreme coordinates on a map model: far off the raster (zero patch), finite paths.
  std::vector<std::vector<double>> far_states;
  std::vector<AgentTrack> far = tracks;
  for (AgentTrack& a : far) {
    far_states.emplace_back(a.states, a.states + static_cast<size_t>(a.num_steps) * static_cast<size_t>(a.state_dim));
    for (int r = 0; r < a.num_steps; ++r) {
      far_states.back()[static_cast<size_t>(r * a.state_dim)] += 1e6;
      far_states.back()[static_cast<size_t>(r * a.state_dim) + 1] -= 1e6;
    }
    a.states = far_states.back().data();
  }
  EXPECT_TRUE((*victim)->predict(g->scene(far), t, req, out).ok());
  for (size_t a = 0; a < out.num_agents(); ++a)
    for (int i = 0; i < out.horizon() * 2; ++i) EXPECT_TRUE(std::isfinite(out.most_likely(a)[i]));
  // Far beyond any raster and float range (1e300 m, heading 1e300 rad): accepted,
  // no undefined behaviour in the map crop (guards in map_patch.cpp).
  for (size_t i = 0; i < far.size(); ++i) {
    const size_t dim = static_cast<size_t>(far[i].state_dim);
    for (size_t r = 0; r < far_states[i].size(); r += dim) {
      far_states[i][r] = 1e300;
      if (dim > 6) far_states[i][r + 6] = 1e300;  // the heading
    }
  }
  (void)(*victim)->predict(g->scene(far), t, req, out);
  // Recovery: bit for bit equal to a clean predictor on the golden scene.
  for (const auto& c : g->cases) {
    ASSERT_TRUE((*victim)->predict(good, c.t, req, out).ok());
    ASSERT_TRUE((*clean)->predict(good, c.t, req, clean_out).ok());
    ASSERT_GT(out.num_agents(), 0u);
    EXPECT_EQ(testing::output_bytes(out, req), testing::output_bytes(clean_out, req)) << "t = " << c.t;
  }
}

// ---------------------------------------------------------------- online step

TEST(HostileOnline, SkippedAndBadFramesThenTheStreamStaysCorrect) {
  auto model = Model::load(testing::model_path("eth_vel"));
  ASSERT_TRUE(model.ok());
  auto scene = testing::eth_scene();
  const Scene s = scene.scene();
  OnlineOptions o;
  o.max_agents = 128;
  auto victim = OnlinePredictor::create(*model, o), clean = OnlinePredictor::create(*model, o);
  ASSERT_TRUE(victim.ok() && clean.ok());
  Prediction out = (*victim)->make_prediction(), clean_out = (*clean)->make_prediction();
  const PredictRequest req = testing::full_request(10);
  std::vector<FrameAgent> frame;
  int refused = 0;
  for (int t = 120; t < 145; ++t) {
    testing::frame_at(s, t, false, frame);
    ASSERT_TRUE((*clean)->step(t, Frame{frame.data(), frame.size()}).ok());
    if (t > 121 && t % 4 == 0 && !frame.empty()) {
      // A skipped step (t + 1), a repeated one (t - 1), a NaN position, a huge frame.
      EXPECT_EQ((*victim)->step(t + 1, Frame{frame.data(), frame.size()}).code(), StatusCode::invalid_argument);
      EXPECT_EQ((*victim)->step(t - 1, Frame{frame.data(), frame.size()}).code(), StatusCode::invalid_argument);
      std::vector<double> row(frame[0].state, frame[0].state + 6);
      row[0] = kNaN;
      std::vector<FrameAgent> nan_frame = frame;
      nan_frame[0].state = row.data();
      EXPECT_FALSE((*victim)->step(t, Frame{nan_frame.data(), nan_frame.size()}).ok());
      std::vector<FrameAgent> dup = frame;
      dup.push_back(frame[0]);
      EXPECT_FALSE((*victim)->step(t, Frame{dup.data(), dup.size()}).ok());
      std::vector<FrameAgent> alien = frame;
      alien[0].type = "ALIEN";
      EXPECT_FALSE((*victim)->step(t, Frame{alien.data(), alien.size()}).ok());
      EXPECT_EQ((*victim)->last_t(), t - 1);
      refused += 5;
    }
    ASSERT_TRUE((*victim)->step(t, Frame{frame.data(), frame.size()}).ok()) << t;
    ASSERT_TRUE((*victim)->predict(req, out).ok());
    ASSERT_TRUE((*clean)->predict(req, clean_out).ok());
    EXPECT_EQ(testing::output_bytes(out, req), testing::output_bytes(clean_out, req)) << "t = " << t;
  }
  EXPECT_GT(refused, 0);
}

}  // namespace
}  // namespace trajrt
