// OnlinePredictor::step() and predict() perform zero heap allocations in both encoder
// modes, with full states and with positions only, while agents come and go (every
// operator new in this binary is counted, as in no_allocation_test.cpp).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "../graph/test_files.h"
#include "online_stream.h"
#include "test_scenes.h"
#include "trajrt/online_predictor.h"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};

void* counted_alloc(std::size_t n, std::size_t align = 0) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  void* p = align ? std::aligned_alloc(align, (n + align - 1) / align * align) : std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return counted_alloc(n); }
void* operator new[](std::size_t n) { return counted_alloc(n); }
void* operator new(std::size_t n, std::align_val_t a) { return counted_alloc(n, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted_alloc(n, static_cast<std::size_t>(a)); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try { return counted_alloc(n); } catch (...) { return nullptr; }
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }

namespace trajrt {
namespace {

TEST(OnlineNoAllocation, StepAndPredictAllocateNothing) {
  for (const char* name : {"eth_vel", "eth_attention_radius_3"}) {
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
        const int end = testing::scene_end(view);
        for (int t = 0; t < end; ++t) {
          testing::frame_at(view, t, positions_only, frame);  // the caller's frame: not counted
          g_allocations = 0;
          g_counting = true;
          const Status s = online.step(t, Frame{frame.data(), frame.size()});
          const Status p = s.ok() ? online.predict(request, out) : s;
          g_counting = false;
          ASSERT_TRUE(s.ok()) << s;
          ASSERT_TRUE(p.ok()) << p;
          allocations += g_allocations.load();
          predicted += out.num_agents();
        }
        EXPECT_EQ(allocations, 0) << name << " " << online_encoder_name(mode) << (positions_only ? " positions" : " states");
        EXPECT_GT(predicted, 1000u);
      }
    }
  }
}

}  // namespace
}  // namespace trajrt
