// Threaded predictor under stress, the ThreadSanitizer target (tools/test.sh builds it
// in build-tsan/ with -fsanitize=thread): many predict() calls with threads = 2 back to
// back, and two Predictors (threads = 2 each) sharing one Model from two std::threads,
// plus an OnlinePredictor on a third. Every result equals the single-threaded reference
// bit for bit.
#include <gtest/gtest.h>

#include <thread>

#include "../graph/test_files.h"
#include "../runtime/online_stream.h"
#include "../runtime/test_scenes.h"
#include "hardening_util.h"
#include "trajrt/online_predictor.h"
#include "trajrt/predictor.h"

namespace trajrt {
namespace {

const int kTimes[] = {137, 300, 500, 137, 620, 210};

PredictRequest request_for(size_t i) {
  PredictRequest r = testing::full_request(static_cast<int>(5 + 7 * (i % 3)), 100 + i);
  r.most_likely_distribution = i % 2 == 0;
  r.full_distribution = i % 3 == 0;
  return r;
}

std::unique_ptr<Predictor> make(const std::shared_ptr<const Model>& m, int threads, size_t tile) {
  PredictorOptions o;
  o.max_agents = 512;
  o.max_samples = 32;
  o.threads = threads;
  o.decoder_tile_rows = tile;
  auto p = Predictor::create(m, o);
  EXPECT_TRUE(p.ok()) << p.status();
  return p.ok() ? std::move(p).value() : nullptr;
}

class ThreadsStress : public ::testing::Test {
 protected:
  void SetUp() override {
    auto m = Model::load(testing::model_path("eth_attention_radius_3"));
    ASSERT_TRUE(m.ok()) << m.status();
    model_ = *m;
    scene_ = testing::eth_scene();
    auto ref = make(model_, 1, 64);
    ASSERT_TRUE(ref);
    Prediction out = ref->make_prediction();
    for (size_t i = 0; i < std::size(kTimes); ++i) {
      const PredictRequest r = request_for(i);
      ASSERT_TRUE(ref->predict(scene_.scene(), kTimes[i], r, out).ok());
      expected_.push_back(testing::output_bytes(out, r));
    }
  }
  // `rounds` passes over kTimes on `p`; counts mismatches against the reference.
  int run(Predictor& p, int rounds) const {
    Prediction out = p.make_prediction();
    int bad = 0;
    for (int k = 0; k < rounds; ++k)
      for (size_t i = 0; i < std::size(kTimes); ++i) {
        const PredictRequest r = request_for(i);
        if (!p.predict(scene_.scene(), kTimes[i], r, out).ok() || testing::output_bytes(out, r) != expected_[i]) ++bad;
      }
    return bad;
  }
  std::shared_ptr<const Model> model_;
  data::OwnedScene scene_;
  std::vector<std::vector<uint8_t>> expected_;
};

TEST_F(ThreadsStress, ManyPredictCallsBackToBackWithTwoWorkers) {
  auto p = make(model_, 2, 16);  // small tiles: many tasks per call
  ASSERT_TRUE(p);
  EXPECT_EQ(run(*p, 3), 0);
}

TEST_F(ThreadsStress, TwoPredictorsSharingOneModelFromTwoThreads) {
  auto a = make(model_, 2, 16), b = make(model_, 2, 64);
  ASSERT_TRUE(a && b);
  int bad_a = -1, bad_b = -1;
  std::thread ta([&] { bad_a = run(*a, 2); });
  std::thread tb([&] { bad_b = run(*b, 2); });
  ta.join();
  tb.join();
  EXPECT_EQ(bad_a, 0);
  EXPECT_EQ(bad_b, 0);
}

TEST_F(ThreadsStress, PredictorsAndAnOnlinePredictorConcurrently) {
  // The online stream on its own thread while a threaded Predictor runs: the stream's
  // predictions equal the same stream run alone.
  auto stream = [&](OnlinePredictor& online, std::vector<std::vector<uint8_t>>& got) {
    Prediction out = online.make_prediction();
    std::vector<FrameAgent> frame;
    const PredictRequest r = testing::full_request(8, 3);
    for (int t = 100; t < 150; ++t) {
      testing::frame_at(scene_.scene(), t, true, frame);
      if (!online.step(t, Frame{frame.data(), frame.size()}).ok() || !online.predict(r, out).ok()) {
        got.clear();
        return;
      }
      got.push_back(testing::output_bytes(out, r));
    }
  };
  OnlineOptions oo;
  oo.max_agents = 128;
  auto alone = OnlinePredictor::create(model_, oo), together = OnlinePredictor::create(model_, oo);
  ASSERT_TRUE(alone.ok() && together.ok());
  std::vector<std::vector<uint8_t>> want, got;
  stream(**alone, want);
  ASSERT_EQ(want.size(), 50u);
  auto p = make(model_, 2, 16);
  int bad = -1;
  std::thread tp([&] { bad = run(*p, 1); });
  std::thread to([&] { stream(**together, got); });
  tp.join();
  to.join();
  EXPECT_EQ(bad, 0);
  EXPECT_EQ(got, want);
}

}  // namespace
}  // namespace trajrt
