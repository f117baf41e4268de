// A clock for deadline tests that does not depend on the machine's speed: it advances one
// microsecond per reading. The decoder reads a Deadline's clock once when predict() starts
// it and once before each claim past the most likely modes, so under TickClock a budget of
// n + 1 us lets exactly n claims start (budget_for_claims).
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

// The budget under TickClock that lets `claims` claims start after the required rows.
inline int64_t budget_for_claims(int claims) { return claims + 1; }

}  // namespace trajrt::testing
