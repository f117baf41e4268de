// OnlinePredictor::step() and predict() perform zero heap allocations in both encoder
// modes, with full states and with positions only, while agents come and go (every
// operator new in this binary is counted, as in no_allocation_test.cpp); ped_birnn for the
// incremental bi-rnn influence.
#include <gtest/gtest.h>

#include <algorithm>

#include <atomic>
#include <cstdlib>
#include <new>

#include "../graph/test_files.h"
#include "allocation_counter.h"
#include "online_stream.h"
#include "test_scenes.h"
#include "trajrt/online_predictor.h"

namespace trajrt {
namespace {

TEST(OnlineNoAllocation, StepAndPredictAllocateNothing) {
  for (const char* name : {"eth_vel", "eth_attention_radius_3", "ped_birnn"}) {
    auto model = Model::load(testing::model_path(name));
    ASSERT_TRUE(model.ok()) << model.status();
    auto scene = testing::eth_scene();
    const Scene view = scene.scene();
    for (OnlineEncoder mode : {OnlineEncoder::window, OnlineEncoder::incremental}) {
      for (bool positions_only : {false, true}) {
        OnlineOptions options;
        options.encoder = mode;
        options.max_agents = 64;
        options.max_samples = 20;
        options.decoder_tile_rows = 100;
        OnlinePredictor online(*model, options);
        ASSERT_TRUE(online.status().ok()) << online.status();
        Prediction out = online.make_prediction();
        PredictRequest request;
        request.all_modes = true;
        request.most_likely_distribution = true;
        request.full_distribution = true;
        request.num_samples = 20;
        request.keep_condition = true;
        std::vector<FrameAgent> frame;
        frame.reserve(view.num_agents);
        long allocations = 0;
        size_t predicted = 0;
        // The first 250 steps: agents come and go often enough, and the sanitizer build
        // (tens of times slower) stays quick.
        const int end = std::min(testing::scene_end(view), 250);
        for (int t = 0; t < end; ++t) {
          testing::frame_at(view, t, positions_only, frame);  // the caller's frame: not counted
          testing::g_allocations = 0;
          testing::g_counting = true;
          const Status s = online.step(t, Frame{frame.data(), frame.size()});
          const Status p = s.ok() ? online.predict(request, out) : s;
          testing::g_counting = false;
          ASSERT_TRUE(s.ok()) << s;
          ASSERT_TRUE(p.ok()) << p;
          allocations += testing::g_allocations.load();
          predicted += out.num_agents();
        }
        EXPECT_EQ(allocations, 0) << name << " " << online_encoder_name(mode)
                                  << (positions_only ? " positions" : " states");
        EXPECT_GT(predicted, 150u);
      }
    }
  }
}

}  // namespace
}  // namespace trajrt
