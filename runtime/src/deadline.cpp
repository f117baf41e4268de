#include "deadline.h"

#include <algorithm>
#include <atomic>

namespace trajrt::detail {
namespace {

std::atomic<Deadline::Now> g_test_clock{nullptr};
constexpr int64_t kMaxBudgetUs = 1'000'000'000'000;

}  // namespace

Deadline::Now Deadline::clock() {
  const Now now = g_test_clock.load(std::memory_order_relaxed);
  return now ? now : &Clock::now;
}

Deadline Deadline::start(int64_t budget_us) {
  Deadline d;
  if (budget_us <= 0) return d;
  d.set_ = true;
  // Capped at ~11.6 days so that the time point cannot overflow; longer is "never".
  d.at_ = clock()() + std::chrono::microseconds(std::min<int64_t>(budget_us, kMaxBudgetUs));
  return d;
}

void Deadline::set_clock_for_tests(Now now) { g_test_clock.store(now, std::memory_order_relaxed); }

}  // namespace trajrt::detail
