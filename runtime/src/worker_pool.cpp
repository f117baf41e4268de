#include "worker_pool.h"

#include <algorithm>
#include <exception>
#include <string>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define TRAJRT_CPU_RELAX() _mm_pause()
#else
#define TRAJRT_CPU_RELAX() std::this_thread::yield()
#endif

namespace trajrt::detail {
namespace {

// Spins until done() or the window passes; true when done() became true.
template <class Done>
bool spin_until(std::chrono::microseconds window, Done done) {
  const auto deadline = std::chrono::steady_clock::now() + window;
  for (;;) {
    for (int i = 0; i < 64; ++i) {
      if (done()) return true;
      TRAJRT_CPU_RELAX();
    }
    if (std::chrono::steady_clock::now() >= deadline) return done();
  }
}

uint32_t generation_of(uint64_t state) { return static_cast<uint32_t>(state >> 32); }

}  // namespace

WorkerPool::WorkerPool(size_t threads, std::chrono::microseconds spin, BeforeJoin before_join)
    : spin_(spin), before_join_(before_join) {
  try {
    helpers_.reserve(threads);
    for (size_t part = 1; part < threads; ++part) helpers_.emplace_back([this, part] { helper_loop(part); });
  } catch (...) {
    // No destructor runs for a constructor that throws, and a joinable std::thread
    // destroyed with helpers_ would call std::terminate: the helpers started so far stop here.
    stop_helpers();
    throw;
  }
}

Result<std::unique_ptr<WorkerPool>> WorkerPool::create(int threads, int spin_us) {
  if (threads < 1 || threads > 64) return Status::InvalidArgument("threads = " + std::to_string(threads) + " (1..64)");
  if (spin_us < 0 || spin_us > 1000000)
    return Status::InvalidArgument("spin_us = " + std::to_string(spin_us) + " (0..1000000)");
  try {
    return std::make_unique<WorkerPool>(static_cast<size_t>(threads), std::chrono::microseconds(spin_us));
  } catch (const std::exception& e) {  // std::system_error from std::thread, std::bad_alloc
    return Status::Internal(std::string("cannot start the decoder threads: ") + e.what());
  }
}

WorkerPool::~WorkerPool() { stop_helpers(); }

void WorkerPool::stop_helpers() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true);
  }
  start_.notify_all();
  for (std::thread& t : helpers_) t.join();
}

void WorkerPool::run(Job fn, void* ctx, size_t total_units, size_t claims) {
  if (claims <= 1) {
    fn(ctx, 0);
    return;
  }
  if (helpers_.empty() || skip_ > 0) {
    if (skip_ > 0) --skip_;
    fn(ctx, 0);
    return;
  }
  run_with_helpers(fn, ctx, total_units);
}

void WorkerPool::run_with_helpers(Job fn, void* ctx, size_t total_units) {
  {
    std::lock_guard<std::mutex> lock(mutex_);  // a parking helper cannot miss the new job
    fn_ = fn;
    ctx_ = ctx;
    finished_.store(0, std::memory_order_relaxed);
    if (++generation_ == 0) generation_ = 1;  // 0 is "no job yet"
    state_.store((uint64_t{generation_} << 32) | kOpen, std::memory_order_release);
  }
  start_.notify_all();
  const auto begin = std::chrono::steady_clock::now();
  const size_t own_units = fn(ctx, 0);
  const auto own_done = std::chrono::steady_clock::now();
  // Close the job: from here no helper joins, so `joined` is final.
  const size_t joined = state_.fetch_and(~kOpen, std::memory_order_acq_rel) & kJoinedMask;
  auto all_done = [&] { return finished_.load(std::memory_order_acquire) == joined; };
  if (!spin_until(spin_, all_done)) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, all_done);
  }
  // What the caller alone would have taken at its own pace; the helpers did all of the
  // job when the caller did nothing, which paid.
  const auto took = std::chrono::steady_clock::now() - begin;
  const auto alone =
      (own_done - begin) * static_cast<double>(total_units) / static_cast<double>(std::max<size_t>(own_units, 1));
  if (own_units > 0 && took > alone + std::chrono::microseconds(5)) {
    backoff_ = std::min(kMaxBackoff, std::max<uint32_t>(1, backoff_ * 2));
    skip_ = backoff_;
  } else {
    backoff_ /= 2;
  }
}

bool WorkerPool::try_join(uint32_t generation) {
  uint64_t s = state_.load(std::memory_order_acquire);
  while (generation_of(s) == generation && (s & kOpen))
    if (state_.compare_exchange_weak(s, s + 1, std::memory_order_acq_rel, std::memory_order_acquire)) return true;
  return false;
}

void WorkerPool::helper_loop(size_t part) {
  uint32_t seen = 0;
  auto new_job = [&] {
    return stop_.load(std::memory_order_acquire) || generation_of(state_.load(std::memory_order_acquire)) != seen;
  };
  for (;;) {
    if (!spin_until(spin_, new_job)) {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, new_job);
    }
    if (stop_.load(std::memory_order_acquire)) return;
    seen = generation_of(state_.load(std::memory_order_acquire));
    if (before_join_) before_join_(part);
    if (!try_join(seen)) continue;  // the caller finished the job alone
    fn_(ctx_, part);
    finished_.fetch_add(1, std::memory_order_acq_rel);
    std::lock_guard<std::mutex> lock(mutex_);  // the caller may be about to wait: no lost wake-up
    done_.notify_one();
  }
}

}  // namespace trajrt::detail
