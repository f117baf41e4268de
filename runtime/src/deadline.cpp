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

bool ClaimPacer::may_start() {
  std::lock_guard<std::mutex> lock(mutex_);
  const Deadline::Clock::time_point now = Deadline::now();
  if (started_ == 0) first_ = now;
  const Deadline::Clock::duration mean =
      started_ == 0 ? Deadline::Clock::duration::zero()
                    : (now - first_) * static_cast<int64_t>(threads_) / static_cast<int64_t>(started_);
  if (deadline_.passed_at(now + mean)) return false;
  ++started_;
  return true;
}

void Deadline::set_clock_for_tests(Now now) { g_test_clock.store(now, std::memory_order_relaxed); }

}  // namespace trajrt::detail
