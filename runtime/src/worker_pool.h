// WorkerPool: persistent worker threads that each run one part of a job.
//
// The threads are started once (constructor); run() hands every worker its index, runs
// part 0 on the calling thread, and returns when all parts are done. No thread is
// started, and nothing is allocated, per run(). Not reentrant: one run() at a time.
//
// Waiting: a helper that finished a part spins for a short window (kSpin) before it
// parks on a condition variable, and so does run() for the helpers' completion. Back-to-
// back calls (a robot's perception loop, a bench) then hand work over without a wake-up:
// a parked thread woken on a busy machine may be placed on the caller's core and run
// only after the caller's own part, which serializes the two halves of a short call.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <thread>
#include <vector>

namespace trajrt::detail {

class WorkerPool {
 public:
  static constexpr std::chrono::microseconds kSpin{300};

  // `threads` parts in all: threads - 1 helper threads plus the caller.
  explicit WorkerPool(size_t threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  size_t threads() const { return helpers_.size() + 1; }

  // Calls fn(ctx, part) for part = 0..threads()-1, part 0 on this thread.
  void run(void (*fn)(void* ctx, size_t part), void* ctx);

 private:
  void helper_loop(size_t part);
  std::vector<std::thread> helpers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  void (*fn_)(void*, size_t) = nullptr;  // written under mutex_ before generation_ moves
  void* ctx_ = nullptr;
  std::atomic<size_t> generation_{0};
  std::atomic<size_t> pending_{0};
  std::atomic<bool> stop_{false};
};

}  // namespace trajrt::detail
