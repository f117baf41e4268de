// ArenaPlanner: buffers live at the same time never share bytes; disjoint
// lifetimes do share, so the arena is smaller than the sum.
#include <gtest/gtest.h>

#include <random>

#include "trajrt/arena_planner.h"

namespace trajrt {
namespace {

TEST(ArenaPlanner, RandomLifetimesNeverOverlapWhileLive) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 200; ++trial) {
    ArenaPlanner p(64);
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
  ArenaPlanner p(64);
  p.add_buffer(1000, 0, 1);
  p.add_buffer(1000, 2, 3);
  p.add_buffer(1000, 4, 5);
  p.plan();
  EXPECT_EQ(p.arena_bytes(), 1024u);
  EXPECT_FALSE(p.any_buffers_overlap());
}

TEST(ArenaPlanner, ChainKeepsOnlyNeighboursApart) {
  ArenaPlanner p(64);
  for (int i = 0; i < 10; ++i) p.add_buffer(640, i, i + 1);  // each overlaps its successor
  p.plan();
  EXPECT_EQ(p.arena_bytes(), 1280u);
  EXPECT_FALSE(p.any_buffers_overlap());
}

}  // namespace
}  // namespace trajrt
