// Deadline: a predict() call's time budget (PredictRequest::deadline_us) as the decoder
// claims see it.
//
// The budget starts when predict() is entered, so it covers the encoders as well as the
// decoder: what a real-time caller wants to bound is the whole call. The decoder checks
// passed() before it claims rows beyond the ones it must decode (every agent's most
// likely mode), never inside a claim: a call overruns its deadline by at most one claim
// per thread plus those mandatory rows.
//
// The clock is std::chrono::steady_clock unless a test replaces it
// (set_clock_for_tests), so that the tests of "some modes decoded" do not depend on the
// machine's speed. Reading the clock allocates nothing; passed() may be called from any
// decoder thread.
#pragma once

#include <chrono>
#include <cstdint>

namespace trajrt::detail {

class Deadline {
 public:
  using Clock = std::chrono::steady_clock;
  using Now = Clock::time_point (*)();

  Deadline() = default;  // no deadline
  // A deadline `budget_us` microseconds from now; budget_us = 0: none.
  static Deadline start(int64_t budget_us);

  bool set() const { return set_; }
  bool passed() const { return set_ && clock()() >= at_; }

  // Test hook: the clock of every later start() and passed() (null: steady_clock::now).
  // Set it while no predict() runs.
  static void set_clock_for_tests(Now now);

 private:
  static Now clock();
  bool set_ = false;
  Clock::time_point at_{};
};

}  // namespace trajrt::detail
