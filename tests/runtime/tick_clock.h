// A clock for deadline tests that does not depend on the machine's speed: it advances one
// microsecond per reading. The decoder reads a Deadline's clock once when predict() starts
// it and once before each claim past the most likely modes, so under TickClock a budget
// lets an exact number of claims start (budget_for_claims).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>

#include "deadline.h"

namespace trajrt::testing {

inline detail::Deadline::Clock::time_point tick_clock() {
  static std::atomic<int64_t> ticks{0};
  return detail::Deadline::Clock::time_point(std::chrono::microseconds(ticks.fetch_add(1) + 1));
}

// Installs tick_clock as the Deadline clock for one scope.
struct TickClock {
  TickClock() { detail::Deadline::set_clock_for_tests(&tick_clock); }
  ~TickClock() { detail::Deadline::set_clock_for_tests(nullptr); }
  TickClock(const TickClock&) = delete;
  TickClock& operator=(const TickClock&) = delete;
};

// The budget under TickClock that lets `claims` claims start after the required rows, on a
// predictor of `threads` decoder threads (detail::ClaimPacer). Claim k reads tick k of the
// job. The first starts while tick 1 is before the deadline; claim k >= 2 while tick k plus
// the job's mean claim is, and that mean is threads x (k - 1) ticks / (k - 1) claims. So n >= 1
// claims need a budget of n + threads + 1 ticks, and none a budget of 1, whichever thread
// reads which tick.
inline int64_t budget_for_claims(int claims, int threads) { return claims == 0 ? 1 : claims + threads + 1; }

}  // namespace trajrt::testing
