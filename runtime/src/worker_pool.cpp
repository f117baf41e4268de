#include "worker_pool.h"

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
bool spin_until(Done done) {
  const auto deadline = std::chrono::steady_clock::now() + WorkerPool::kSpin;
  for (;;) {
    for (int i = 0; i < 64; ++i) {
      if (done()) return true;
      TRAJRT_CPU_RELAX();
    }
    if (std::chrono::steady_clock::now() >= deadline) return done();
  }
}

}  // namespace

WorkerPool::WorkerPool(size_t threads) {
  for (size_t part = 1; part < threads; ++part) helpers_.emplace_back([this, part] { helper_loop(part); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true);
  }
  start_.notify_all();
  for (std::thread& t : helpers_) t.join();
}

void WorkerPool::run(void (*fn)(void*, size_t), void* ctx) {
  if (helpers_.empty()) {
    fn(ctx, 0);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fn_ = fn;
    ctx_ = ctx;
    pending_.store(helpers_.size());
    generation_.fetch_add(1);
  }
  start_.notify_all();
  fn(ctx, 0);
  if (spin_until([this] { return pending_.load() == 0; })) return;
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [this] { return pending_.load() == 0; });
}

void WorkerPool::helper_loop(size_t part) {
  size_t seen = 0;
  for (;;) {
    spin_until([&] { return stop_.load() || generation_.load() != seen; });
    void (*fn)(void*, size_t);
    void* ctx;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stop_.load() || generation_.load() != seen; });
      if (stop_.load()) return;
      seen = generation_.load();
      fn = fn_;
      ctx = ctx_;
    }
    fn(ctx, part);
    if (pending_.fetch_sub(1) == 1) {
      std::lock_guard<std::mutex> lock(mutex_);  // the caller may be about to wait: no lost wake-up
      done_.notify_one();
    }
  }
}

}  // namespace trajrt::detail
