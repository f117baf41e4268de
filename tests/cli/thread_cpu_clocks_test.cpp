// ThreadCpuClocks counts another thread's CPU time up to the moment of the read. A helper
// thread spins until its own clock has advanced 30 ms and then waits, alive, while the test
// reads: the sum must hold those 30 ms whatever the machine's load (CPU time, not wall time,
// is what the helper waits for), while this thread sleeps. CLOCK_PROCESS_CPUTIME_ID, read the
// same way, need not.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <ctime>
#include <thread>

#include "../../tools/cli/thread_cpu_clocks.h"

namespace trajrt::cli {
namespace {

double own_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

TEST(ThreadCpuClocks, CountsAnotherThreadsTimeUpToTheRead) {
  std::atomic<int> phase{0};  // 1: helper started, 2: helper spun 30 ms, 3: may exit
  std::thread helper([&] {
    phase = 1;
    while (phase.load() < 2) {}  // wait for the first read
    const double start = own_cpu_us();
    while (own_cpu_us() - start < 30000) {}
    phase = 3;
    while (phase.load() < 4) std::this_thread::yield();
  });
  while (phase.load() < 1) std::this_thread::yield();
  ThreadCpuClocks clocks;
  EXPECT_GE(clocks.threads(), 2u);  // this thread and the helper
  std::vector<double> before, after;
  clocks.read(before);
  phase = 2;
  // Sleeping, not spinning: this thread's own time stays small, so the 30 ms can only be the
  // helper's.
  while (phase.load() < 3) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  clocks.read(after);
  phase = 4;
  helper.join();
  EXPECT_GE(ThreadCpuClocks::spent_us(before, after), 30000.0);
  // After the helper has exited its clock reads -1 and counts nothing.
  std::vector<double> gone;
  clocks.read(gone);
  EXPECT_GE(ThreadCpuClocks::spent_us(after, gone), 0.0);
}

}  // namespace
}  // namespace trajrt::cli
