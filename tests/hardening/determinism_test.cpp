// Determinism: the same inputs and seed give bit-identical outputs across predictors,
// across processes (a child process of this test binary, with its own address-space
// layout) and across thread counts 1 and 2; the online predictor likewise across
// instances and after reset().
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

#include "../graph/test_files.h"
#include "../runtime/online_stream.h"
#include "../runtime/test_scenes.h"
#include "eth_ucy_reader.h"
#include "hardening_util.h"
#include "synthetic_scene.h"
#include "trajrt/online_predictor.h"
#include "trajrt/predictor.h"

namespace trajrt {
namespace {

// Every output of eth_attention_radius_3 at a few timesteps, full request (40 samples).
std::vector<uint8_t> offline_outputs(int threads) {
  std::vector<uint8_t> all;
  auto model = Model::load(testing::model_path("eth_attention_radius_3"));
  EXPECT_TRUE(model.ok()) << model.status();
  if (!model.ok()) return all;
  PredictorOptions o;
  o.max_agents = 512;
  o.max_samples = 40;
  o.threads = threads;
  o.decoder_tile_rows = 32;
  auto p = Predictor::create(*model, o);
  EXPECT_TRUE(p.ok()) << p.status();
  Prediction out = (*p)->make_prediction();
  auto scene = testing::eth_scene();
  for (int t : {137, 300, 500}) {
    const PredictRequest r = testing::full_request(40, 1234 + static_cast<uint64_t>(t));
    EXPECT_TRUE((*p)->predict(scene.scene(), t, r, out).ok());
    auto b = testing::output_bytes(out, r);
    all.insert(all.end(), b.begin(), b.end());
  }
  return all;
}

std::vector<uint8_t> online_outputs(OnlinePredictor& online) {
  std::vector<uint8_t> all;
  auto scene = testing::eth_scene();
  Prediction out = online.make_prediction();
  std::vector<FrameAgent> frame;
  const PredictRequest r = testing::full_request(10, 99);
  online.reset();
  for (int t = 120; t < 150; ++t) {
    testing::frame_at(scene.scene(), t, true, frame);
    EXPECT_TRUE(online.step(t, Frame{frame.data(), frame.size()}).ok());
    EXPECT_TRUE(online.predict(r, out).ok());
    auto b = testing::output_bytes(out, r);
    all.insert(all.end(), b.begin(), b.end());
  }
  return all;
}

TEST(Determinism, TwoPredictorsAndThreadCountsOneAndTwo) {
  const auto one = offline_outputs(1);
  ASSERT_GT(one.size(), 1000u);
  EXPECT_EQ(offline_outputs(1), one) << "a second predictor differs";
  EXPECT_EQ(offline_outputs(2), one) << "threads = 2 differs from threads = 1";
}

// The decoder's claim plans on two threads against one thread's run: 60 pedestrians with 25
// modes and 20 samples (1500 and 1200 rows, 24 and 19 claims of 64: the tail claims shrink)
// and 6 (150 and 120 rows: 3 claims made 4, 2 kept), every output bit for bit.
std::vector<uint8_t> synthetic_outputs(const std::shared_ptr<const Model>& model, size_t agents, int threads) {
  PredictorOptions o;
  o.max_agents = 64;
  o.max_samples = 20;
  o.threads = threads;
  auto p = Predictor::create(model, o);
  EXPECT_TRUE(p.ok()) << p.status();
  if (!p.ok()) return {};
  auto scene = data::synthetic_pedestrian_scene(agents, 9, 0.4, data::pedestrian_state(*model));
  EXPECT_TRUE(scene.ok()) << scene.status();
  if (!scene.ok()) return {};
  Prediction out = (*p)->make_prediction();
  const PredictRequest r = testing::full_request(20, 5);
  EXPECT_TRUE((*p)->predict(scene->scene(), 8, r, out).ok());
  EXPECT_EQ(out.num_agents(), agents);
  return testing::output_bytes(out, r);
}

TEST(Determinism, ManyAndFewClaimsOnTwoThreadsEqualOneThread) {
  auto model = Model::load(testing::model_path("eth_vel"));
  ASSERT_TRUE(model.ok()) << model.status();
  for (size_t agents : {size_t{6}, size_t{60}}) {
    const auto one = synthetic_outputs(*model, agents, 1);
    ASSERT_GT(one.size(), 1000u);
    EXPECT_EQ(synthetic_outputs(*model, agents, 2), one) << agents << " agents: threads = 2 differs";
  }
}

// The child half of AcrossProcesses: writes its outputs where TRAJRT_DETERMINISM_OUT says.
TEST(Determinism, ChildWritesOutputs) {
  const char* path = std::getenv("TRAJRT_DETERMINISM_OUT");
  if (!path) GTEST_SKIP() << "only run as the child of AcrossProcesses";
  const auto bytes = offline_outputs(2);
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(f.good());
}

TEST(Determinism, AcrossProcesses) {
  if (std::getenv("TRAJRT_DETERMINISM_OUT")) GTEST_SKIP() << "in the child";
  const std::string path = ::testing::TempDir() + "/trajrt_determinism_" + std::to_string(getpid()) + ".bin";
  // /proc/self/exe in the shell would be the shell: resolve this binary first.
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  ASSERT_GT(n, 0);
  self[n] = 0;
  const std::string run = "TRAJRT_DETERMINISM_OUT='" + path + "' '" + self +
                          "' --gtest_filter=Determinism.ChildWritesOutputs > /dev/null 2>&1";
  ASSERT_EQ(std::system(run.c_str()), 0) << run;
  std::ifstream f(path, std::ios::binary);
  const std::vector<uint8_t> child((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::remove(path.c_str());
  EXPECT_EQ(child, offline_outputs(1)) << "another process (threads = 2) differs";
}

TEST(Determinism, OnlinePredictorAcrossInstancesAndResets) {
  auto model = Model::load(testing::model_path("eth_vel"));
  ASSERT_TRUE(model.ok());
  for (OnlineEncoder e : {OnlineEncoder::window, OnlineEncoder::incremental}) {
    OnlineOptions o;
    o.encoder = e;
    o.max_agents = 128;
    auto a = OnlinePredictor::create(*model, o), b = OnlinePredictor::create(*model, o);
    ASSERT_TRUE(a.ok() && b.ok());
    const auto first = online_outputs(**a);
    ASSERT_GT(first.size(), 1000u);
    EXPECT_EQ(online_outputs(**b), first) << online_encoder_name(e) << ": another instance differs";
    EXPECT_EQ(online_outputs(**a), first) << online_encoder_name(e) << ": after reset() differs";
  }
}

}  // namespace
}  // namespace trajrt
