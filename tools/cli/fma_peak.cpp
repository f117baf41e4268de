#include "fma_peak.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>

namespace trajrt::cli {

FmaPeak::FmaPeak(int threads, double sample_us) : kernels_(kernels::select_kernels()), threads_(std::max(1, threads)) {
  // Calibrate the rounds per sample on one short run, so every path's sample lasts about sample_us.
  constexpr size_t kCalibrationRounds = 20000;
  float sink = 0.f;
  const auto a = std::chrono::steady_clock::now();
  kernels_->fma_probe(kCalibrationRounds, &sink);
  const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - a).count();
  rounds_ = std::max<size_t>(1000, static_cast<size_t>(kCalibrationRounds * sample_us / std::max(us, 1e-3)));
}

double FmaPeak::run(size_t rounds) const {
  using Clock = std::chrono::steady_clock;
  const size_t n = static_cast<size_t>(threads_);
  std::vector<Clock::time_point> start(n), end(n);
  std::vector<uint64_t> flops(n, 0);
  std::vector<float> sink(n, 0.f);
  std::atomic<size_t> ready{0};
  auto body = [&](size_t i) {
    ready.fetch_add(1);
    while (ready.load() < n) {}
    start[i] = Clock::now();
    flops[i] = kernels_->fma_probe(rounds, &sink[i]);
    end[i] = Clock::now();
  };
  std::vector<std::thread> helpers;
  for (size_t i = 1; i < n; ++i) helpers.emplace_back(body, i);
  body(0);
  for (std::thread& t : helpers) t.join();
  const double us = std::chrono::duration<double, std::micro>(*std::max_element(end.begin(), end.end()) -
                                                              *std::min_element(start.begin(), start.end()))
                        .count();
  uint64_t total = 0;
  for (uint64_t f : flops) total += f;
  return static_cast<double>(total) / std::max(us, 1e-3) * 1e-3;  // FLOP/us -> GFLOP/s
}

double FmaPeak::sample() {
  gflops_.push_back(run(rounds_));
  return gflops_.back();
}

double FmaPeak::peak_gflops() const { return gflops_.empty() ? 0 : *std::max_element(gflops_.begin(), gflops_.end()); }

double FmaPeak::median_gflops() const {
  if (gflops_.empty()) return 0;
  std::vector<double> sorted = gflops_;
  std::sort(sorted.begin(), sorted.end());
  return sorted[sorted.size() / 2];
}

}  // namespace trajrt::cli
