// Deadline: a predict() call's time budget (PredictRequest::deadline_us) as the decoder
// claims see it.
//
// The budget starts when predict() is entered, so it covers the encoders as well as the
// decoder: what a real-time caller wants to bound is the whole call. The decoder asks a
// ClaimPacer (below) before it claims rows beyond the ones it must decode (every agent's most
// likely mode), never inside a claim: a call overruns its deadline only by what the pacer's
// estimate of a claim misses (and the first claim, which has none), plus those mandatory rows.
//
// The clock is std::chrono::steady_clock unless a test replaces it
// (set_clock_for_tests), so that the tests of "some modes decoded" do not depend on the
// machine's speed. Reading the clock allocates nothing; now() and passed_at() may be called from any
// decoder thread.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <mutex>

namespace trajrt::detail {

class Deadline {
 public:
  using Clock = std::chrono::steady_clock;
  using Now = Clock::time_point (*)();

  Deadline() = default;  // no deadline
  // A deadline `budget_us` microseconds from now; budget_us = 0: none.
  static Deadline start(int64_t budget_us);

  bool set() const { return set_; }
  bool passed_at(Clock::time_point t) const { return set_ && t >= at_; }
  // The deadline clock's time (steady_clock, or the test clock).
  static Clock::time_point now() { return clock()(); }

  // Test hook: the clock of every later start() and now() (null: steady_clock::now).
  // Set it while no predict() runs.
  static void set_clock_for_tests(Now now);

 private:
  static Now clock();
  bool set_ = false;
  Clock::time_point at_{};
};

// The claims of one decode job under a deadline, from any of the job's threads: may_start()
// before each claim. A claim may start while a claim started now, lasting the job's mean claim
// so far, would end before the deadline (the first claim: while the deadline has not passed).
// The mean is the time since the job's first claim times the threads claiming, over the claims
// started. So a call ends near D instead of up to one claim per thread past it. One clock
// reading per claim, taken under a lock together with the count: the decision does not depend on
// which thread asks, and under the tests' tick clock a budget lets an exact number of claims
// start on any thread count (tick_clock.h). With fewer threads joined than `threads` the mean is
// too long and the job stops early, never late.
class ClaimPacer {
 public:
  ClaimPacer(const Deadline& deadline, size_t threads) : deadline_(deadline), threads_(threads) {}
  bool may_start();

 private:
  const Deadline& deadline_;
  const size_t threads_;
  std::mutex mutex_;
  Deadline::Clock::time_point first_{};
  size_t started_ = 0;
};

}  // namespace trajrt::detail
