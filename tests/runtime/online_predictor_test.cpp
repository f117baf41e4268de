// OnlinePredictor: incremental mode against the original's online goldens; window mode
// equal to the offline Predictor at every step of the same streams (and to the goldens'
// offline_* fields); positions-only inputs; bad frames leave the state intact.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>

#include "../graph/test_files.h"
#include "online_golden_check.h"
#include "online_stream.h"
#include "test_scenes.h"
#include "trajrt/online_predictor.h"
#include "trajrt/predictor.h"

namespace trajrt {
namespace {

struct GoldenCase {
  const char* model;
  const char* file;
};
const GoldenCase kGoldens[] = {{"eth_vel", "eth_vel/eth_test_biwi_eth.json"},
                               {"zara1_attention_radius_3", "zara1_attention_radius_3/zara1_test_crowds_zara01.json"},
                               {"int_ee", "int_ee/synA_intersection.json"},
                               {"int_ee_me", "int_ee_me/synA_intersection.json"}};

std::string golden_path(const char* file) {
  return std::string(TRAJRT_SHARED_DIR) + "/trajectron/goldens_online/" + file;
}

class OnlineGoldens : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(OnlineGoldens, IncrementalMatchesTheOriginalOnlineMode) {
  auto model = Model::load(testing::model_path(GetParam().model));
  ASSERT_TRUE(model.ok()) << model.status();
  auto golden = golden::OnlineGoldenFile::load(golden_path(GetParam().file));
  ASSERT_TRUE(golden.ok()) << golden.status();
  auto result = golden::check_online_golden(*model, *golden);
  ASSERT_TRUE(result.ok()) << result.status();
  std::printf("%s", result->to_text().c_str());
  EXPECT_TRUE(result->ok()) << result->to_text();
  EXPECT_GT(result->cases, 100u);
}

// A vehicle record without its float64 twins cannot be judged: bad input, not a pass.
TEST(OnlineGoldenInput, UnicycleRecordWithoutFloat64TwinsIsRefused) {
  auto model = Model::load(testing::model_path("int_ee"));
  ASSERT_TRUE(model.ok()) << model.status();
  for (bool strip_modes : {false, true}) {
    auto golden = golden::OnlineGoldenFile::load(golden_path("int_ee/synA_intersection.json"));
    ASSERT_TRUE(golden.ok()) << golden.status();
    size_t vehicles = 0;
    for (golden::OnlineStep& step : golden->steps)
      for (golden::OnlineRecord& r : step.nodes)
        if (!r.ml_f64.empty()) {
          ++vehicles;
          (strip_modes ? r.modes_f64 : r.ml_f64) = {};
        }
    ASSERT_GT(vehicles, 0u);
    auto result = golden::check_online_golden(*model, *golden);
    ASSERT_FALSE(result.ok()) << (strip_modes ? "modes_f64" : "ml_f64") << " stripped";
    EXPECT_EQ(result.status().code(), StatusCode::invalid_argument);
    EXPECT_NE(result.status().message().find("float64 twins"), std::string::npos) << result.status();
  }
}

// Largest |a - b| per field, split by dynamics.
struct MaxErr {
  std::map<std::string, double> err;
  std::map<std::string, size_t> n;
  void add(const std::string& f, double a, double b) {
    const double e = std::fabs(a - b);
    err[f] = std::max(err[f], std::isnan(e) ? INFINITY : e);
    ++n[f];
  }
  double operator[](const std::string& f) const {
    auto it = err.find(f);
    return it == err.end() ? 0 : it->second;
  }
  void print(const char* what) const {
    for (auto& [f, e] : err) std::printf("  %s %-22s max %.3e (%zu values)\n", what, f.c_str(), e, n.at(f));
  }
};

TEST_P(OnlineGoldens, WindowEqualsOfflineAtEveryStep) {
  auto model = Model::load(testing::model_path(GetParam().model));
  ASSERT_TRUE(model.ok()) << model.status();
  auto golden = golden::OnlineGoldenFile::load(golden_path(GetParam().file));
  ASSERT_TRUE(golden.ok()) << golden.status();
  const std::vector<AgentTrack> tracks = golden->tracks();
  const Scene scene = golden->scene(tracks);

  OnlineOptions oo;
  oo.max_agents = tracks.size();
  oo.max_samples = 0;
  auto online = OnlinePredictor::create(*model, oo);
  ASSERT_TRUE(online.ok()) << online.status();
  if (golden->has_map) (*online)->set_map(&golden->map);
  PredictorOptions po;
  po.max_agents = tracks.size();
  po.max_samples = 0;
  auto offline = Predictor::create(*model, po);
  ASSERT_TRUE(offline.ok()) << offline.status();
  Prediction on = (*online)->make_prediction(), off = (*offline)->make_prediction();
  PredictRequest request;
  request.all_modes = true;

  MaxErr vs_offline, vs_golden;
  size_t compared = 0, golden_records = 0;
  std::vector<FrameAgent> frame;
  for (const golden::OnlineStep& step : golden->steps) {
    const int t = step.t;
    testing::frame_at(scene, t, false, frame);
    ASSERT_TRUE((*online)->step(t, Frame{frame.data(), frame.size()}).ok());
    ASSERT_TRUE((*online)->predict(request, on).ok());
    ASSERT_TRUE((*offline)->predict(scene, t, request, off).ok());
    ASSERT_EQ(on.num_agents(), off.num_agents()) << "t=" << t;
    const int K = on.num_modes(), PH = on.horizon();
    for (size_t a = 0; a < on.num_agents(); ++a) {
      const std::string id(tracks[off.agent(a).scene_index].id);
      size_t b = on.num_agents();
      for (size_t k = 0; k < on.num_agents(); ++k)
        if ((*online)->agent_id(on.agent(k).scene_index) == id) b = k;
      ASSERT_LT(b, on.num_agents()) << "t=" << t << " agent " << id << " predicted offline only";
      const bool uni = model->get()->graph().agents[static_cast<size_t>(off.agent(a).agent_type)].dynamics.kind ==
                       DynamicsKind::Unicycle;
      const std::string sfx = uni ? "_unicycle" : "";
      for (int k = 0; k < K; ++k) vs_offline.add("pz" + sfx, on.pz(b)[k], off.pz(a)[k]);
      for (int k = 0; k < PH * 2; ++k) vs_offline.add("ml" + sfx, on.most_likely(b)[k], off.most_likely(a)[k]);
      for (int z = 0; z < K; ++z)
        for (int k = 0; k < PH * 2; ++k) vs_offline.add("modes" + sfx, on.mode(b, z)[k], off.mode(a, z)[k]);
      ++compared;
      // The goldens' offline_* fields (the original's Trajectron.predict on the full scene).
      for (const golden::OnlineRecord& r : step.nodes) {
        if (r.id != id || r.offline_pz.empty()) continue;
        ++golden_records;
        // Vehicles against the float64 twins (tools/golden/golden_check.h).
        const golden::Array& ml = uni ? r.offline_ml_f64 : r.offline_ml;
        const golden::Array& modes = uni ? r.offline_modes_f64 : r.offline_modes;
        ASSERT_EQ(ml.data.size(), static_cast<size_t>(PH * 2)) << "t=" << t << " " << id;
        ASSERT_EQ(modes.data.size(), static_cast<size_t>(K * PH * 2)) << "t=" << t << " " << id;
        for (int k = 0; k < K; ++k) vs_golden.add("pz" + sfx, on.pz(b)[k], r.offline_pz.data[static_cast<size_t>(k)]);
        for (int k = 0; k < PH * 2; ++k)
          vs_golden.add("ml" + sfx, on.most_likely(b)[k], ml.data[static_cast<size_t>(k)]);
        for (int z = 0; z < K; ++z)
          for (int k = 0; k < PH * 2; ++k)
            vs_golden.add("modes" + sfx, on.mode(b, z)[k], modes.data[static_cast<size_t>(z * PH * 2 + k)]);
      }
    }
  }
  std::printf("%s: %zu agent-steps against trajrt offline, %zu against the goldens' offline_*\n", GetParam().model,
              compared, golden_records);
  vs_offline.print("window vs trajrt offline");
  vs_golden.print("window vs golden offline_*");
  EXPECT_GT(compared, 100u);
  EXPECT_GT(golden_records, 100u);
  // Same scene, step and derivative: the same computation (up to neighbour summation order).
  for (const char* f : {"pz", "pz_unicycle"}) EXPECT_LE(vs_offline[f], 1e-5) << f;
  for (const char* f : {"ml", "modes", "ml_unicycle", "modes_unicycle"}) EXPECT_LE(vs_offline[f], 1e-4) << f;
  // Against the original's offline predictions: the offline goldens' contract (vehicle
  // positions against offline_ml_f64 / offline_modes_f64).
  EXPECT_LE(vs_golden["pz"], 1e-5);
  EXPECT_LE(vs_golden["pz_unicycle"], 1e-5);
  EXPECT_LE(vs_golden["ml"], 1e-4);
  EXPECT_LE(vs_golden["modes"], 1e-4);
  EXPECT_LE(vs_golden["ml_unicycle"], golden::kUnicycleTolerance);
  EXPECT_LE(vs_golden["modes_unicycle"], golden::kUnicycleTolerance);
}

INSTANTIATE_TEST_SUITE_P(Files, OnlineGoldens, ::testing::ValuesIn(kGoldens),
                         [](const ::testing::TestParamInfo<GoldenCase>& p) { return std::string(p.param.model); });

// Window mode on the whole ETH test scene (agents come and go, long histories), with
// full central states and with positions only (causal derivatives): the released model,
// one with N = 2 latents (25 joint modes), one with a position + velocity state and
// Linear dynamics, and the edge variants of goldens_config (mean state combine, bi-rnn
// influence, no edge encoding): the window mode and the offline Predictor share one scene
// front end.
class OnlineWindow : public ::testing::TestWithParam<const char*> {};

TEST_P(OnlineWindow, WholeEthSceneEqualsOffline) {
  auto model = Model::load(testing::model_path(GetParam()));
  ASSERT_TRUE(model.ok()) << model.status();
  const double dt = static_cast<double>((*model)->environment.dt);
  for (bool positions_only : {false, true}) {
    auto owned = data::read_eth_ucy(testing::raw_eth_path(),
                                    positions_only ? data::Derivative::causal : data::Derivative::central, dt,
                                    data::pedestrian_state(**model));
    ASSERT_TRUE(owned.ok());
    const Scene scene = owned->scene();
    OnlineOptions oo;
    oo.max_agents = 64;
    oo.max_samples = 0;
    OnlinePredictor online(*model, oo);
    ASSERT_TRUE(online.status().ok()) << online.status();
    PredictorOptions po;
    po.max_agents = scene.num_agents;
    po.max_samples = 0;
    auto offline = Predictor::create(*model, po);
    ASSERT_TRUE(offline.ok());
    Prediction on = online.make_prediction(), off = (*offline)->make_prediction();
    PredictRequest request;
    request.all_modes = true;
    std::vector<FrameAgent> frame;
    double err = 0, state_err = 0;
    size_t compared = 0, skipped_steps = 0, ml_same = 0;
    const int end = testing::scene_end(scene);
    for (int t = 0; t < end; ++t) {
      testing::frame_at(scene, t, positions_only, frame);
      ASSERT_TRUE(online.step(t, Frame{frame.data(), frame.size()}).ok()) << t;
      // With positions only an agent's first-step velocity is unknown online (0) while the
      // offline causal states use x1 - x0: compare only steps where no agent starts.
      bool someone_starts = false;
      for (size_t i = 0; i < scene.num_agents; ++i) someone_starts |= scene.agents[i].first_timestep == t;
      // The buffers hold the offline states (from an agent's second row on).
      const Scene view = online.scene_view();
      for (size_t v = 0; v < view.num_agents; ++v) {
        const AgentTrack& a = view.agents[v];
        for (size_t i = 0; i < scene.num_agents; ++i) {
          const AgentTrack& b = scene.agents[i];
          if (b.id != a.id) continue;
          for (int s = std::max(a.first_timestep, b.first_timestep + (positions_only ? 1 : 0));
               s < a.first_timestep + a.num_steps; ++s)
            for (int d = 0; d < a.state_dim; ++d)
              state_err = std::max(state_err, std::fabs(a.states[(s - a.first_timestep) * a.state_dim + d] -
                                                        b.states[(s - b.first_timestep) * b.state_dim + d]));
        }
      }
      if (positions_only && someone_starts) {
        ++skipped_steps;
        continue;
      }
      ASSERT_TRUE(online.predict(request, on).ok());
      ASSERT_TRUE((*offline)->predict(scene, t, request, off).ok());
      ASSERT_EQ(on.num_agents(), off.num_agents()) << "t=" << t;
      for (size_t a = 0; a < off.num_agents(); ++a) {
        const std::string_view id = scene.agents[off.agent(a).scene_index].id;
        for (size_t b = 0; b < on.num_agents(); ++b) {
          if (online.agent_id(on.agent(b).scene_index) != id) continue;
          ++compared;
          for (int k = 0; k < on.latent_n() * on.latent_k(); ++k)
            err = std::max(err, double(std::fabs(on.latent_pz(b)[k] - off.latent_pz(a)[k])) * 10);
          for (int k = 0; k < on.num_modes(); ++k)
            err = std::max(err, double(std::fabs(on.pz(b)[k] - off.pz(a)[k])) * 10);
          for (int k = 0; k < on.horizon() * 2; ++k)
            err = std::max(err, double(std::fabs(on.most_likely(b)[k] - off.most_likely(a)[k])));
          ml_same += on.agent(b).most_likely_z == off.agent(a).most_likely_z;
          for (int z = 0; z < on.num_modes(); ++z)
            for (int k = 0; k < on.horizon() * 2; ++k)
              err = std::max(err, double(std::fabs(on.mode(b, z)[k] - off.mode(a, z)[k])));
        }
      }
    }
    std::printf(
        "%s, ETH %s: %zu agent-steps, max |modes|, |ml| or 10|pz| error %.3e, max state error %.3e, "
        "%zu steps skipped\n",
        GetParam(), positions_only ? "positions only (causal)" : "full central states", compared, err, state_err,
        skipped_steps);
    EXPECT_GT(compared, 1000u);
    EXPECT_EQ(ml_same, compared);
    EXPECT_LE(err, 1e-4);
    EXPECT_LE(state_err, 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(Models, OnlineWindow,
                         ::testing::Values("eth_vel", "ped_n2k5", "ped_pv_linear", "ped_mean", "ped_birnn",
                                           "ped_noedge_h8"),
                         [](const ::testing::TestParamInfo<const char*>& p) { return std::string(p.param); });

// The incremental mode runs the mean, bi-rnn and no-edge variants on the ETH stream with
// finite outputs (no online golden exists for them; online_birnn_test checks the bi-rnn's x).
TEST(OnlineIncremental, EdgeVariants) {
  auto owned = data::read_eth_ucy(testing::raw_eth_path(), data::Derivative::central, 0.4);
  ASSERT_TRUE(owned.ok());
  const Scene scene = owned->scene();
  OnlineOptions oo;
  oo.max_agents = 64;
  oo.max_samples = 0;
  oo.encoder = OnlineEncoder::incremental;
  for (const char* name : {"ped_mean", "ped_birnn", "ped_noedge_h8"}) {
    auto model = Model::load(testing::model_path(name));
    ASSERT_TRUE(model.ok()) << model.status();
    OnlinePredictor online(*model, oo);
    ASSERT_TRUE(online.status().ok()) << name << ": " << online.status();
    Prediction on = online.make_prediction();
    PredictRequest request;
    std::vector<FrameAgent> frame;
    size_t predicted = 0;
    for (int t = 0; t < testing::scene_end(scene); ++t) {
      testing::frame_at(scene, t, false, frame);
      ASSERT_TRUE(online.step(t, Frame{frame.data(), frame.size()}).ok()) << name << " t=" << t;
      ASSERT_TRUE(online.predict(request, on).ok()) << name << " t=" << t;
      for (size_t b = 0; b < on.num_agents(); ++b, ++predicted)
        for (int k = 0; k < on.horizon() * 2; ++k)
          ASSERT_TRUE(std::isfinite(on.most_likely(b)[k])) << name << " t=" << t;
    }
    EXPECT_GT(predicted, 1000u) << name;
  }
}

// The incremental mode returns every output kind the offline Predictor does, through the
// same output path (runtime/src/prediction_writer.h): a trajectory for every mode, the most
// likely path equal to its mode's, p(z|x) before pruning (what samples draw from), samples,
// GMMs, and pruning honoured. Before the shared path, every mode was "not kept" (null in
// `predict --json`), pz_unpruned stayed zero (every sample drew z = 0) and prune_topk was
// ignored.
TEST(OnlineIncremental, EveryOutputKind) {
  auto owned = data::read_eth_ucy(testing::raw_eth_path(), data::Derivative::central, 0.4);
  ASSERT_TRUE(owned.ok());
  const Scene scene = owned->scene();
  auto model = Model::load(testing::model_path("eth_vel"));
  ASSERT_TRUE(model.ok()) << model.status();
  OnlineOptions oo;
  oo.max_agents = 64;
  oo.max_samples = 20;
  oo.encoder = OnlineEncoder::incremental;
  OnlinePredictor online(*model, oo);
  ASSERT_TRUE(online.status().ok()) << online.status();
  Prediction on = online.make_prediction();
  std::vector<FrameAgent> frame;
  for (int t = 0; t <= 137; ++t) {
    testing::frame_at(scene, t, false, frame);
    ASSERT_TRUE(online.step(t, Frame{frame.data(), frame.size()}).ok()) << "t=" << t;
  }
  PredictRequest request;
  request.all_modes = true;
  request.most_likely_distribution = true;
  request.full_distribution = true;
  request.num_samples = 20;
  ASSERT_TRUE(online.predict(request, on).ok());
  ASSERT_GT(on.num_agents(), 0u);
  const int K = on.num_modes(), PH = on.horizon();
  for (size_t a = 0; a < on.num_agents(); ++a) {
    double mass = 0;
    for (int k = 0; k < K; ++k) {
      ASSERT_TRUE(on.mode_kept(a, k)) << a << " mode " << k;
      for (int s = 0; s < PH * 2; ++s) ASSERT_TRUE(std::isfinite(on.mode(a, k)[s])) << a << " mode " << k;
      EXPECT_EQ(on.pz_unpruned(a)[k], on.pz(a)[k]);
      mass += on.pz_unpruned(a)[k];
    }
    EXPECT_NEAR(mass, 1.0, 1e-5) << a;
    EXPECT_EQ(std::memcmp(on.most_likely(a), on.mode(a, on.agent(a).most_likely_z), sizeof(float) * PH * 2), 0) << a;
    for (int s = 0; s < PH; ++s) EXPECT_TRUE(std::isfinite(on.most_likely_distribution(a)[s].cov[0])) << a;
    EXPECT_EQ(on.num_samples(), 20);
    EXPECT_NE(std::memcmp(on.sample(a, 0), on.sample(a, 1), sizeof(float) * PH * 2), 0) << a;
  }
  request.prune_topk = 3;
  ASSERT_TRUE(online.predict(request, on).ok());
  for (size_t a = 0; a < on.num_agents(); ++a) {
    EXPECT_EQ(on.num_kept_modes(a), 3) << a;
    EXPECT_TRUE(on.mode_kept(a, on.agent(a).most_likely_z)) << a;
    int nan_modes = 0;
    for (int k = 0; k < K; ++k) nan_modes += std::isnan(on.mode(a, k)[0]) ? 1 : 0;
    EXPECT_EQ(nan_modes, K - 3) << a;
    EXPECT_GT(on.dropped_mass(a), 0.f) << a;
  }
}

// Two decoder threads give the same bits as one, in both encoder modes (streamed ETH, all
// modes plus seeded samples).
TEST(OnlinePredictor, TwoThreadsEqualOne) {
  auto model = Model::load(testing::model_path("eth_vel"));
  ASSERT_TRUE(model.ok()) << model.status();
  auto owned = data::read_eth_ucy(testing::raw_eth_path(), data::Derivative::central,
                                  static_cast<double>((*model)->environment.dt));
  ASSERT_TRUE(owned.ok());
  const Scene scene = owned->scene();
  for (OnlineEncoder mode : {OnlineEncoder::window, OnlineEncoder::incremental}) {
    OnlineOptions oo;
    oo.encoder = mode;
    oo.max_agents = 64;
    oo.max_samples = 5;
    oo.decoder_tile_rows = 40;  // several tiles per thread
    OnlinePredictor one(*model, oo);
    oo.threads = 2;
    OnlinePredictor two(*model, oo);
    ASSERT_TRUE(one.status().ok() && two.status().ok()) << two.status();
    Prediction a = one.make_prediction(), b = two.make_prediction();
    PredictRequest request;
    request.all_modes = true;
    request.num_samples = 5;
    request.seed = 3;
    std::vector<FrameAgent> frame;
    size_t compared = 0;
    for (int t = 0; t < 120; ++t) {
      testing::frame_at(scene, t, false, frame);
      ASSERT_TRUE(one.step(t, Frame{frame.data(), frame.size()}).ok());
      ASSERT_TRUE(two.step(t, Frame{frame.data(), frame.size()}).ok());
      ASSERT_TRUE(one.predict(request, a).ok());
      ASSERT_TRUE(two.predict(request, b).ok());
      ASSERT_EQ(a.num_agents(), b.num_agents());
      for (size_t i = 0; i < a.num_agents(); ++i, ++compared) {
        ASSERT_EQ(std::memcmp(a.mode(i, 0), b.mode(i, 0), sizeof(float) * size_t(a.num_modes() * a.horizon() * 2)), 0)
            << "t=" << t;
        ASSERT_EQ(std::memcmp(a.sample(i, 0), b.sample(i, 0), sizeof(float) * size_t(5 * a.horizon() * 2)), 0)
            << "t=" << t;
      }
    }
    EXPECT_GT(compared, 100u);
  }
}

// A bad frame returns an error and changes nothing.
TEST(OnlinePredictor, BadFramesLeaveEveryAgentIntact) {
  auto model = Model::load(testing::model_path("eth_vel"));
  ASSERT_TRUE(model.ok());
  const double dt = static_cast<double>((*model)->environment.dt);
  auto owned = data::read_eth_ucy(testing::raw_eth_path(), data::Derivative::central, dt);
  ASSERT_TRUE(owned.ok());
  const Scene scene = owned->scene();
  for (OnlineEncoder mode : {OnlineEncoder::window, OnlineEncoder::incremental}) {
    OnlineOptions oo;
    oo.encoder = mode;
    oo.max_agents = 24;
    oo.max_samples = 0;
    OnlinePredictor clean(*model, oo), dirty(*model, oo);
    ASSERT_TRUE(clean.status().ok() && dirty.status().ok());
    Prediction a = clean.make_prediction(), b = dirty.make_prediction();
    PredictRequest request;
    request.all_modes = true;
    std::vector<FrameAgent> frame, bad;
    const double nan_state[6] = {NAN, 0, 0, 0, 0, 0};
    size_t errors = 0;
    for (int t = 100; t < 160; ++t) {
      testing::frame_at(scene, t, false, frame);
      ASSERT_TRUE(clean.step(t, Frame{frame.data(), frame.size()}).ok());
      if (frame.size() >= 2) {
        for (int kind = 0; kind < 5; ++kind) {
          bad = frame;
          if (kind == 0) bad[1].state = nan_state;
          if (kind == 1) bad[1].id = bad[0].id;
          if (kind == 2) bad[0].type = "CYCLIST";
          if (kind == 3) bad.resize(25, bad[0]);  // more than max_agents
          if (kind == 4) bad[0].state_dim = 4;
          Status s = dirty.step(t, Frame{bad.data(), bad.size()});
          EXPECT_FALSE(s.ok()) << "kind " << kind;
          errors += !s.ok();
        }
        EXPECT_FALSE(dirty.step(t + 1, Frame{frame.data(), frame.size()}).ok());  // skips t
      }
      ASSERT_TRUE(dirty.step(t, Frame{frame.data(), frame.size()}).ok()) << t;
      ASSERT_TRUE(clean.predict(request, a).ok());
      ASSERT_TRUE(dirty.predict(request, b).ok());
      ASSERT_EQ(a.num_agents(), b.num_agents());
      for (size_t k = 0; k < a.num_agents(); ++k) {
        ASSERT_EQ(clean.agent_id(a.agent(k).scene_index), dirty.agent_id(b.agent(k).scene_index));
        for (int m = 0; m < a.num_modes(); ++m) ASSERT_EQ(a.pz(k)[m], b.pz(k)[m]);
        for (int m = 0; m < a.horizon() * 2; ++m) ASSERT_EQ(a.mode(k, 3)[m], b.mode(k, 3)[m]);
      }
    }
    EXPECT_GT(errors, 100u);
  }
}

TEST(OnlinePredictor, IncrementalRefusesRobotModelsAndOnlyAgents) {
  auto robot = Model::load(testing::model_path("robot"));
  ASSERT_TRUE(robot.ok());
  OnlineOptions oo;
  oo.encoder = OnlineEncoder::incremental;
  EXPECT_EQ(OnlinePredictor::create(*robot, oo).status().code(), StatusCode::unsupported);
  oo.encoder = OnlineEncoder::window;
  EXPECT_TRUE(OnlinePredictor::create(*robot, oo).ok());
}

}  // namespace
}  // namespace trajrt
