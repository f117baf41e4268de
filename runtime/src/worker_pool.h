// WorkerPool: persistent helper threads that join the caller's jobs when they can.
//
// A job is a function that each participant calls with its own part index (0 is the
// caller, 1.. the helpers) and that claims its work from the job itself, e.g. tiles from a
// shared counter, so that any participant may do any share of it. run() opens the job,
// wakes the helpers, works on it as part 0 until nothing is left to claim, and closes it.
// A helper that has not joined by then never will: the caller waits only for helpers that
// joined and are finishing their last claim. So on a busy machine, where the scheduler
// may not run a woken helper for milliseconds, the caller does the whole job itself and a
// call on two threads costs what it costs on one, not the helper's scheduling delay.
//
// A joined helper can still stall a call: the scheduler may preempt it in the middle of a
// claim for a whole time slice while another process holds its core. The caller cannot
// take that claim over (the helper is still reading the caller's inputs), so instead the
// pool notices such calls and backs off. A job reports how much of it each part did; from
// the caller's own pace the pool estimates what the whole job would have cost the caller
// alone, and when the call took longer than that, the helpers did not pay: the next calls
// run on the caller alone, 1, 2, 4 ... up to kMaxBackoff of them. A call where the helpers
// paid halves the backoff. On an idle machine they always pay and every call uses every
// thread; with a busy core the calls degrade towards one thread's cost.
//
// Waiting: an idle helper spins for `spin` before it parks on a condition variable, and so
// does run() for a joined helper's last claim. Back-to-back calls (a perception loop, a
// bench) then hand work over without a wake-up. spin = 0 parks at once, for callers that
// care more about CPU use than about the wake-up latency.
//
// No thread is started and nothing is allocated per run(). Not reentrant: one run() at a
// time.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "trajrt/status.h"

namespace trajrt::detail {

class WorkerPool {
 public:
  static constexpr std::chrono::microseconds kDefaultSpin{300};
  static constexpr uint32_t kMaxBackoff = 64;  // calls on the caller alone after repeated stalls
  // Test hook: called by a helper that saw a new job, before it tries to join it.
  using BeforeJoin = void (*)(size_t part);

  // `threads` participants in all: threads - 1 helper threads plus the caller.
  explicit WorkerPool(size_t threads, std::chrono::microseconds spin = kDefaultSpin, BeforeJoin before_join = nullptr);
  // The pool for PredictorOptions / OnlineOptions: threads 1..64, spin_us 0..1e6. A thread
  // that cannot be started is a Status, not an exception.
  static Result<std::unique_ptr<WorkerPool>> create(int threads, int spin_us);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  size_t threads() const { return helpers_.size() + 1; }
  // Calls left that run on the caller alone (the stall backoff above); for tests.
  uint32_t calls_without_helpers() const { return skip_; }

  // A job: claims its work from ctx and returns how many of the job's units it did.
  using Job = size_t (*)(void* ctx, size_t part);

  // Calls fn(ctx, 0) on this thread and fn(ctx, part) on each helper that joins in time;
  // returns when every call has returned. `total_units` is the job's size in fn's units,
  // `claims` the number of claims it divides into. A job of one claim runs on the caller
  // alone and leaves the backoff as it is: a helper could only add its hand-off, and that
  // hand-off would count as a stall (at 1 agent, the most-likely row's one-row job backed
  // off the 25-mode job that follows it, so calls took one thread's time at random).
  void run(Job fn, void* ctx, size_t total_units, size_t claims);

 private:
  void stop_helpers();  // tells every started helper to stop and joins it
  // state_: [63:32] job generation, bit 31 open, [30:0] helpers joined.
  static constexpr uint64_t kOpen = uint64_t{1} << 31;
  static constexpr uint64_t kJoinedMask = kOpen - 1;

  void helper_loop(size_t part);
  void run_with_helpers(Job fn, void* ctx, size_t total_units);
  bool try_join(uint32_t generation);

  std::vector<std::thread> helpers_;
  std::chrono::microseconds spin_;
  BeforeJoin before_join_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  // Written before state_ opens a job (release) and read by a helper after it joined
  // (acquire); run() does not change them until every joined helper has finished.
  Job fn_ = nullptr;
  void* ctx_ = nullptr;
  uint32_t generation_ = 0;  // the caller's count of jobs
  std::atomic<uint64_t> state_{0};
  std::atomic<size_t> finished_{0};  // joined helpers done with this job
  std::atomic<bool> stop_{false};
  uint32_t skip_ = 0, backoff_ = 0;  // caller-only state of the stall backoff
};

}  // namespace trajrt::detail
