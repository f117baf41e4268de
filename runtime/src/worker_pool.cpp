#include "worker_pool.h"

namespace trajrt::detail {

WorkerPool::WorkerPool(size_t threads) {
  for (size_t part = 1; part < threads; ++part) helpers_.emplace_back([this, part] { helper_loop(part); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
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
    pending_ = helpers_.size();
    ++generation_;
  }
  start_.notify_all();
  fn(ctx, 0);
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [this] { return pending_ == 0; });
}

void WorkerPool::helper_loop(size_t part) {
  size_t seen = 0;
  for (;;) {
    void (*fn)(void*, size_t);
    void* ctx;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      fn = fn_;
      ctx = ctx_;
    }
    fn(ctx, part);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (--pending_ == 0) done_.notify_one();
    }
  }
}

}  // namespace trajrt::detail
