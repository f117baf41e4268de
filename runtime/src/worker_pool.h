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
#include <mutex>
#include <thread>
#include <memory>
#include <vector>

#include "trajrt/status.h"

namespace trajrt::detail {

class WorkerPool {
 public:
  static constexpr std::chrono::microseconds kDefaultSpin{300};
  // Test hook: called by a helper that saw a new job, before it tries to join it.
  using BeforeJoin = void (*)(size_t part);

  // `threads` participants in all: threads - 1 helper threads plus the caller.
  explicit WorkerPool(size_t threads, std::chrono::microseconds spin = kDefaultSpin,
                      BeforeJoin before_join = nullptr);
  // The pool for PredictorOptions / OnlineOptions: threads 1..64, spin_us 0..1e6. A thread
  // that cannot be started is a Status, not an exception.
  static Result<std::unique_ptr<WorkerPool>> create(int threads, int spin_us);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  size_t threads() const { return helpers_.size() + 1; }

  // Calls fn(ctx, 0) on this thread and fn(ctx, part) on each helper that joins in time;
  // returns when every call has returned. fn must claim its work from ctx.
  void run(void (*fn)(void* ctx, size_t part), void* ctx);

 private:
  // state_: [63:32] job generation, bit 31 open, [30:0] helpers joined.
  static constexpr uint64_t kOpen = uint64_t{1} << 31;
  static constexpr uint64_t kJoinedMask = kOpen - 1;

  void helper_loop(size_t part);
  bool try_join(uint32_t generation);

  std::vector<std::thread> helpers_;
  std::chrono::microseconds spin_;
  BeforeJoin before_join_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  // Written before state_ opens a job (release) and read by a helper after it joined
  // (acquire); run() does not change them until every joined helper has finished.
  void (*fn_)(void*, size_t) = nullptr;
  void* ctx_ = nullptr;
  uint32_t generation_ = 0;  // the caller's count of jobs
  std::atomic<uint64_t> state_{0};
  std::atomic<size_t> finished_{0};  // joined helpers done with this job
  std::atomic<bool> stop_{false};
};

}  // namespace trajrt::detail
