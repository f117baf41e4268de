#include "thread_cpu_clocks.h"

#include <dirent.h>

#include <cstdlib>

namespace trajrt::cli {
namespace {

// The CPU clock of thread `tid` of this process: what glibc's pthread_getcpuclockid returns
// for a pthread_t, from the kernel's encoding (~tid << 3 | CPUCLOCK_PERTHREAD | CPUCLOCK_SCHED),
// which is part of Linux's ABI; the helper threads are not ours to hold a pthread_t of.
clockid_t thread_clock(long tid) { return static_cast<clockid_t>((~static_cast<unsigned long>(tid) << 3) | 6); }

}  // namespace

ThreadCpuClocks::ThreadCpuClocks() {
  DIR* tasks = opendir("/proc/self/task");
  if (!tasks) return;
  while (const dirent* e = readdir(tasks)) {
    char* end = nullptr;
    const long tid = std::strtol(e->d_name, &end, 10);
    if (end != e->d_name && *end == 0 && tid > 0) clocks_.push_back(thread_clock(tid));
  }
  closedir(tasks);
}

void ThreadCpuClocks::read(std::vector<double>& us) const {
  us.resize(clocks_.size());
  for (size_t i = 0; i < clocks_.size(); ++i) {
    timespec ts{};
    us[i] = clock_gettime(clocks_[i], &ts) == 0
                ? static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3
                : -1.0;
  }
}

double ThreadCpuClocks::spent_us(const std::vector<double>& before, const std::vector<double>& after) {
  double sum = 0;
  for (size_t i = 0; i < before.size() && i < after.size(); ++i)
    if (before[i] >= 0 && after[i] >= 0) sum += after[i] - before[i];
  return sum;
}

}  // namespace trajrt::cli
