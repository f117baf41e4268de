// ArenaPlanner: buffers live at the same time never share bytes; disjoint
// lifetimes do share, so the arena is smaller than the sum. With red zones (the sanitizer
// build's default) every buffer is followed by poisoned bytes.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "trajrt/arena_planner.h"

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/asan_interface.h>
#define TRAJRT_TEST_ASAN 1
#endif

namespace trajrt {
namespace {

TEST(ArenaPlanner, RandomLifetimesNeverOverlapWhileLive) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 200; ++trial) {
    ArenaPlanner p(64, 0);
    const int n = 1 + static_cast<int>(rng() % 40);
    size_t sum = 0;
    for (int i = 0; i < n; ++i) {
      const int a = static_cast<int>(rng() % 30), len = static_cast<int>(rng() % 10);
      const size_t bytes = rng() % 5000;
      sum += (bytes + 63) / 64 * 64;
      p.add_buffer(bytes, a, a + len);
    }
    p.plan();
    EXPECT_FALSE(p.any_buffers_overlap()) << "trial " << trial;
    EXPECT_LE(p.arena_bytes(), sum);
    for (size_t i = 0; i < p.num_buffers(); ++i) EXPECT_EQ(p.offset(static_cast<int>(i)) % 64, 0u);
  }
}

TEST(ArenaPlanner, DisjointLifetimesShare) {
  ArenaPlanner p(64, 0);
  p.add_buffer(1000, 0, 1);
  p.add_buffer(1000, 2, 3);
  p.add_buffer(1000, 4, 5);
  p.plan();
  EXPECT_EQ(p.arena_bytes(), 1024u);
  EXPECT_FALSE(p.any_buffers_overlap());
}

TEST(ArenaPlanner, ChainKeepsOnlyNeighboursApart) {
  ArenaPlanner p(64, 0);
  for (int i = 0; i < 10; ++i) p.add_buffer(640, i, i + 1);  // each overlaps its successor
  p.plan();
  EXPECT_EQ(p.arena_bytes(), 1280u);
  EXPECT_FALSE(p.any_buffers_overlap());
}

TEST(ArenaPlanner, RedZonesKeepEveryBufferApart) {
  ArenaPlanner p(64, 64);
  p.add_buffer(1000, 0, 1);
  p.add_buffer(1000, 2, 3);  // disjoint lifetimes: shared without red zones
  p.add_buffer(0, 4, 5);
  p.plan();
  EXPECT_EQ(p.offset(0), 0u);
  EXPECT_EQ(p.offset(1), 1088u);  // 1000 bytes + 64 of red zone, aligned
  EXPECT_EQ(p.offset(2), 2176u);
  EXPECT_EQ(p.arena_bytes(), 2240u);
  EXPECT_FALSE(p.any_buffers_overlap());
}

#ifdef TRAJRT_TEST_ASAN
TEST(ArenaPlanner, RedZonesArePoisonedUnderAsan) {
  ArenaPlanner p(64, 64);
  p.add_buffer(1000, 0, 1);
  p.add_buffer(64, 0, 1);
  p.plan();
  std::vector<unsigned char> arena(p.arena_bytes() + 64);
  unsigned char* base = arena.data() + (64 - reinterpret_cast<uintptr_t>(arena.data()) % 64) % 64;
  p.poison_red_zones(base);
  EXPECT_FALSE(__asan_address_is_poisoned(base + 999));
  EXPECT_TRUE(__asan_address_is_poisoned(base + 1000));  // the first byte past buffer 0
  EXPECT_TRUE(__asan_address_is_poisoned(base + p.offset(1) - 1));
  EXPECT_FALSE(__asan_address_is_poisoned(base + p.offset(1)));
  EXPECT_TRUE(__asan_address_is_poisoned(base + p.offset(1) + 64));
  ASAN_UNPOISON_MEMORY_REGION(arena.data(), arena.size());  // the vector frees it normally
}
#endif

}  // namespace
}  // namespace trajrt
