// End-to-end predict() latency (scene graph to outputs) on deterministic synthetic
// scenes: 1, 10, 50, 200 agents x {most likely, 25 modes, 20 samples} x {1, 2} threads.
// Per-call real time with repetitions; p50 and p99 as custom statistics.
//   build/bin/predict_benchmark --benchmark_repetitions=5 [--benchmark_filter=modes]
// The model: $TRAJRT_BENCH_MODEL, default build/models/eth_vel.trajrt (the converted
// released ETH model; any pedestrian model works).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "synthetic_scene.h"
#include "trajrt/predictor.h"

namespace {

std::shared_ptr<const trajrt::Model> bench_model() {
  static std::shared_ptr<const trajrt::Model> model = [] {
    const char* env = std::getenv("TRAJRT_BENCH_MODEL");
    auto m = trajrt::Model::load(env ? env : TRAJRT_DEFAULT_BENCH_MODEL);
    return m.ok() ? *m : nullptr;
  }();
  return model;
}

enum Output { kMostLikely = 0, kModes = 1, kSamples = 2 };

void BM_Predict(benchmark::State& state) {
  const size_t agents = static_cast<size_t>(state.range(0));
  const auto output = static_cast<Output>(state.range(1));
  const int threads = static_cast<int>(state.range(2));
  auto model = bench_model();
  if (!model) {
    state.SkipWithError("cannot load the benchmark model (set TRAJRT_BENCH_MODEL)");
    return;
  }
  auto scene = trajrt::data::synthetic_pedestrian_scene(agents, 9, model->environment.dt);
  trajrt::PredictorOptions o;
  o.max_agents = agents;
  o.max_neighbors = agents;
  o.max_samples = 20;
  o.threads = threads;
  auto predictor = trajrt::Predictor::create(model, o);
  if (!predictor.ok()) {
    state.SkipWithError(predictor.status().message().c_str());
    return;
  }
  trajrt::Prediction out = (*predictor)->make_prediction();
  trajrt::PredictRequest request;
  request.all_modes = output == kModes;
  request.num_samples = output == kSamples ? 20 : 0;
  const trajrt::Scene view = scene.scene();
  for (int i = 0; i < 3; ++i) (void)(*predictor)->predict(view, 8, request, out);  // warm-up
  for (auto _ : state) {
    trajrt::Status s = (*predictor)->predict(view, 8, request, out);
    if (!s.ok()) state.SkipWithError(s.message().c_str());
    benchmark::DoNotOptimize(out);
  }
  state.counters["s_per_agent"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * agents,
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetLabel((*predictor)->kernel_path());
}

double percentile(const std::vector<double>& v, double q) {
  std::vector<double> s = v;
  std::sort(s.begin(), s.end());
  return s[std::min(s.size() - 1, static_cast<size_t>(q * static_cast<double>(s.size())))];
}

}  // namespace

BENCHMARK(BM_Predict)
    ->ArgNames({"agents", "output", "threads"})
    ->ArgsProduct({{1, 10, 50, 200}, {kMostLikely, kModes, kSamples}, {1, 2}})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime()
    ->ComputeStatistics("p50", [](const std::vector<double>& v) { return percentile(v, 0.5); })
    ->ComputeStatistics("p99", [](const std::vector<double>& v) { return percentile(v, 0.99); });

BENCHMARK_MAIN();
