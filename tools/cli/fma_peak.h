// The machine's fp32 FMA peak, measured on T threads at once with the fastest kernel
// path's register-resident FMA probe (KernelTable::fma_probe, no memory traffic): what
// `trajrt bench` divides a call's FLOPs by for its floor. On a shared machine the peak
// moves with the load, so bench measures it in the same run as the calls, before and
// after them (sample()). The peak is the best sample: what the machine does when the load
// lets it (a median would fold the other processes' share into the floor and flatter the
// ratio).
//
// Each sample starts T threads, lines them up on a spin barrier, runs the probe on each
// for about `sample_us` and divides all their FLOPs by the wall time from the first start
// to the last finish: a thread the scheduler delays lowers the figure, as it would slow a
// call. Allocates (threads, the sample list); not for the timed path.
#pragma once

#include <string>
#include <vector>

#include "trajrt/kernels/kernel_table.h"

namespace trajrt::cli {

class FmaPeak {
 public:
  FmaPeak(int threads, double sample_us = 1000);
  // One measurement; returns its GFLOP/s and keeps it for peak_gflops() and median_gflops().
  double sample();
  double peak_gflops() const;    // the best sample
  double median_gflops() const;  // for telling a loaded run
  size_t samples() const { return gflops_.size(); }
  const char* kernel_path() const { return kernels_->name; }

 private:
  double run(size_t rounds) const;  // GFLOP/s of one T-thread run of `rounds` rounds per thread

  const kernels::KernelTable* kernels_;
  int threads_;
  size_t rounds_ = 1;
  std::vector<double> gflops_;
};

}  // namespace trajrt::cli
