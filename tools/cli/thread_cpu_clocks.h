// The CPU time of a process's threads, read exactly, for `trajrt bench`'s median_cpu_us.
//
// CLOCK_PROCESS_CPUTIME_ID adds another thread's time only when the scheduler accounts it (at
// its ticks and switches), not up to the moment of the read: for a 0.9 ms call on two
// threads it gave the caller's time alone (1.0 x the wall time, where both threads worked).
// Each thread's own clock is exact whenever it is read, so bench sums those instead: the
// threads that run when it starts timing (the caller and the decoder's helper threads, which
// live as long as the Predictor).
#pragma once

#include <ctime>
#include <vector>

namespace trajrt::cli {

class ThreadCpuClocks {
 public:
  ThreadCpuClocks();  // the process's threads now (/proc/self/task)

  size_t threads() const { return clocks_.size(); }
  // Each thread's CPU time so far, in us, into `us` (sized threads()); -1 for one that has
  // exited since.
  void read(std::vector<double>& us) const;
  // The CPU time the threads alive at both reads spent between them.
  static double spent_us(const std::vector<double>& before, const std::vector<double>& after);

 private:
  std::vector<clockid_t> clocks_;
};

}  // namespace trajrt::cli
