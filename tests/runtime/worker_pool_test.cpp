// WorkerPool: every claim of a job is done exactly once whoever does it, the caller never
// waits for a helper that has not joined (a helper held back before it joins, as a busy
// machine's scheduler may hold it, leaves the whole job to the caller), and a call that
// stalled on a joined helper makes the next calls run on the caller alone for a while.
#include "worker_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace trajrt::detail {
namespace {

// A job of `items` unit claims; each participant records what it claimed.
struct CountingJob {
  explicit CountingJob(size_t items, size_t parts) : done(items), by_part(parts) {
    for (auto& d : done) d.store(0);
  }
  std::vector<std::atomic<int>> done;
  std::vector<std::atomic<size_t>> by_part;
  std::atomic<size_t> next{0};
  static size_t run(void* ctx, size_t part) {
    auto* job = static_cast<CountingJob*>(ctx);
    size_t mine = 0;
    for (size_t i; (i = job->next.fetch_add(1)) < job->done.size(); ++mine) {
      job->done[i].fetch_add(1);
      job->by_part[part].fetch_add(1);
    }
    return mine;
  }
  bool each_once() const {
    for (const auto& d : done)
      if (d.load() != 1) return false;
    return true;
  }
};

TEST(WorkerPool, EveryClaimRunsExactlyOnce) {
  for (size_t threads : {1, 2, 4})
    for (int spin_us : {0, 300}) {
      WorkerPool pool(threads, std::chrono::microseconds(spin_us));
      for (int call = 0; call < 200; ++call) {
        CountingJob job(1 + static_cast<size_t>(call) % 37, threads);
        pool.run(&CountingJob::run, &job, job.done.size(), job.done.size());
        ASSERT_TRUE(job.each_once()) << threads << " threads, spin " << spin_us << ", call " << call;
      }
    }
}

// Holds helpers before they join until the test lets them go.
struct Gate {
  std::mutex m;
  std::condition_variable cv;
  bool open = false;
  std::atomic<int> waiting{0};
  void hold() {
    std::unique_lock<std::mutex> lock(m);
    waiting.fetch_add(1);
    cv.wait(lock, [&] { return open; });
  }
  void release() {
    {
      std::lock_guard<std::mutex> lock(m);
      open = true;
    }
    cv.notify_all();
  }
};
Gate* gate = nullptr;

TEST(WorkerPool, CallerFinishesAloneWhenHelpersHaveNotJoined) {
  Gate g;
  gate = &g;
  {  // the pool (its helper reads `gate` before every join) ends before `gate` is reset
    WorkerPool pool(2, std::chrono::microseconds(0), [](size_t) { gate->hold(); });
    CountingJob first(50, 2);
    pool.run(&CountingJob::run, &first, first.done.size(), first.done.size());  // returns although the helper is held
    EXPECT_TRUE(first.each_once());
    EXPECT_EQ(first.by_part[0].load(), 50u);
    EXPECT_EQ(first.by_part[1].load(), 0u);
    g.release();  // the helper now finds the job closed and must not touch it
    for (int call = 0; call < 100; ++call) {
      CountingJob job(64, 2);
      pool.run(&CountingJob::run, &job, job.done.size(), job.done.size());
      ASSERT_TRUE(job.each_once()) << "call " << call;
    }
    EXPECT_EQ(first.by_part[1].load(), 0u);
  }
  gate = nullptr;
}

// A job whose helper holds its claim for 50 ms (as a helper preempted by another process
// would) while the caller waits for it to join first.
struct StallingJob {
  std::atomic<bool> helper_claimed{false};
  std::atomic<size_t> by_helper{0};
  static constexpr size_t kUnits = 2;  // one for the caller, one for the helper
  static size_t run(void* ctx, size_t part) {
    auto* job = static_cast<StallingJob*>(ctx);
    if (part != 0) {
      job->by_helper.fetch_add(1);
      job->helper_claimed.store(true);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      return 1;
    }
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (!job->helper_claimed.load() && std::chrono::steady_clock::now() < give_up) std::this_thread::yield();
    return 1;
  }
};

TEST(WorkerPool, StalledCallsBackOffToTheCallerAlone) {
  WorkerPool pool(2, std::chrono::microseconds(300));
  StallingJob first;
  pool.run(&StallingJob::run, &first, StallingJob::kUnits, StallingJob::kUnits);
  ASSERT_EQ(first.by_helper.load(), 1u) << "the helper did not join in 2 s";
  EXPECT_EQ(pool.calls_without_helpers(), 1u);  // the stall was noticed
  StallingJob alone;
  pool.run(&StallingJob::run, &alone, StallingJob::kUnits,
           StallingJob::kUnits);  // runs on the caller only (it gives up waiting after 2 s)
  EXPECT_EQ(alone.by_helper.load(), 0u);
  EXPECT_EQ(pool.calls_without_helpers(), 0u);
  StallingJob second;
  pool.run(&StallingJob::run, &second, StallingJob::kUnits, StallingJob::kUnits);
  ASSERT_EQ(second.by_helper.load(), 1u);
  EXPECT_EQ(pool.calls_without_helpers(), 2u);  // backoff doubles on a repeated stall
  for (int i = 0; i < 2; ++i) {
    CountingJob job(64, 2);
    pool.run(&CountingJob::run, &job, job.done.size(), job.done.size());
    EXPECT_TRUE(job.each_once());
    EXPECT_EQ(job.by_part[1].load(), 0u);
  }
  EXPECT_EQ(pool.calls_without_helpers(), 0u);
  for (int call = 0; call < 5; ++call) {  // helpers in use again, results complete
    CountingJob job(64, 2);
    pool.run(&CountingJob::run, &job, job.done.size(), job.done.size());
    ASSERT_TRUE(job.each_once());
  }
}

std::atomic<int> g_helper_wake_ups{0};

// The most-likely row of a lone agent is a job of one claim: no helper is woken for it
// and the backoff stays as it was, so the multi-claim job after it keeps its helpers.
TEST(WorkerPool, OneClaimJobRunsOnTheCallerAndLeavesTheBackoffAlone) {
  WorkerPool pool(2, std::chrono::microseconds(300), [](size_t) { g_helper_wake_ups.fetch_add(1); });
  for (int call = 0; call < 200; ++call) {
    CountingJob job(1, 2);
    pool.run(&CountingJob::run, &job, 1, 1);
    ASSERT_TRUE(job.each_once());
    ASSERT_EQ(job.by_part[0].load(), 1u);
  }
  EXPECT_EQ(g_helper_wake_ups.load(), 0);
  EXPECT_EQ(pool.calls_without_helpers(), 0u);
  StallingJob stalled;  // a real stall still backs off, and a one-claim job does not use up the backoff
  pool.run(&StallingJob::run, &stalled, StallingJob::kUnits, StallingJob::kUnits);
  ASSERT_EQ(stalled.by_helper.load(), 1u) << "the helper did not join in 2 s";
  EXPECT_EQ(pool.calls_without_helpers(), 1u);
  CountingJob one(1, 2);
  pool.run(&CountingJob::run, &one, 1, 1);
  EXPECT_EQ(pool.calls_without_helpers(), 1u);
}

TEST(WorkerPool, CreateRefusesBadOptions) {
  EXPECT_FALSE(WorkerPool::create(0, 300).ok());
  EXPECT_FALSE(WorkerPool::create(65, 300).ok());
  EXPECT_FALSE(WorkerPool::create(2, -1).ok());
  auto pool = WorkerPool::create(2, 0);
  ASSERT_TRUE(pool.ok()) << pool.status().message();
  EXPECT_EQ((*pool)->threads(), 2u);
}

}  // namespace
}  // namespace trajrt::detail
