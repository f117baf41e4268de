// Online (streaming) latency: one step() + predict() per iteration (25 modes, the most
// likely path), window and incremental modes, against the offline Predictor::predict
// on the same scene and step, for 1, 10 and 50 agents, one thread.
//   build/bin/online_benchmark [--benchmark_repetitions=5]
// The scene: data::synthetic_pedestrian_scene (agents 1.6 m apart walking ~1.3 m/s),
// streamed with full states; $TRAJRT_BENCH_MODEL or build/models/eth_vel.trajrt.
// The original's online mode (OnlineTrajectron.incremental_forward + sample_model) takes
// 3.4-3.6 ms per agent per step on this machine kind, one thread.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <vector>

#include "synthetic_scene.h"
#include "trajrt/online_predictor.h"
#include "trajrt/predictor.h"

namespace {

constexpr int kSteps = 400;

std::shared_ptr<const trajrt::Model> bench_model() {
  static std::shared_ptr<const trajrt::Model> model = [] {
    const char* env = std::getenv("TRAJRT_BENCH_MODEL");
    auto m = trajrt::Model::load(env ? env : TRAJRT_DEFAULT_BENCH_MODEL);
    return m.ok() ? *m : nullptr;
  }();
  return model;
}

trajrt::PredictRequest modes_request() {
  trajrt::PredictRequest r;
  r.most_likely = true;
  r.all_modes = true;
  return r;
}

void frame_at(const trajrt::Scene& s, int t, std::vector<trajrt::FrameAgent>& out) {
  out.clear();
  for (size_t i = 0; i < s.num_agents; ++i) {
    const trajrt::AgentTrack& a = s.agents[i];
    if (t < a.first_timestep || t >= a.first_timestep + a.num_steps) continue;
    trajrt::FrameAgent f;
    f.id = a.id;
    f.type = a.type;
    f.state = a.states + static_cast<size_t>(t - a.first_timestep) * static_cast<size_t>(a.state_dim);
    f.state_dim = a.state_dim;
    out.push_back(f);
  }
}

void BM_Online(benchmark::State& state, trajrt::OnlineEncoder mode) {
  auto model = bench_model();
  if (!model) return state.SkipWithError("no model (set TRAJRT_BENCH_MODEL)");
  const size_t agents = static_cast<size_t>(state.range(0));
  trajrt::data::OwnedScene owned = trajrt::data::synthetic_pedestrian_scene(agents, kSteps);
  const trajrt::Scene scene = owned.scene();
  trajrt::OnlineOptions options;
  options.encoder = mode;
  options.max_agents = agents;
  options.threads = static_cast<int>(state.range(1));
  options.max_samples = 0;
  trajrt::OnlinePredictor online(model, options);
  if (!online.status().ok()) return state.SkipWithError(online.status().message().c_str());
  trajrt::Prediction out = online.make_prediction();
  const trajrt::PredictRequest request = modes_request();
  std::vector<trajrt::FrameAgent> frame;
  frame.reserve(agents);
  // Warm up past the history window so every step runs the full model.
  int t = 0;
  for (; t < 10; ++t) {
    frame_at(scene, t, frame);
    (void)online.step(t, trajrt::Frame{frame.data(), frame.size()});
  }
  for (auto _ : state) {
    if (t == kSteps) {
      state.PauseTiming();
      online.reset();
      for (t = 0; t < 10; ++t) {
        frame_at(scene, t, frame);
        (void)online.step(t, trajrt::Frame{frame.data(), frame.size()});
      }
      state.ResumeTiming();
    }
    frame_at(scene, t, frame);
    trajrt::Status s = online.step(t, trajrt::Frame{frame.data(), frame.size()});
    if (s.ok()) s = online.predict(request, out);
    if (!s.ok()) return state.SkipWithError(s.message().c_str());
    benchmark::DoNotOptimize(out.most_likely(0));
    ++t;
  }
  state.counters["agents"] = static_cast<double>(agents);
}

void BM_Offline(benchmark::State& state) {
  auto model = bench_model();
  if (!model) return state.SkipWithError("no model (set TRAJRT_BENCH_MODEL)");
  const size_t agents = static_cast<size_t>(state.range(0));
  trajrt::data::OwnedScene owned = trajrt::data::synthetic_pedestrian_scene(agents, kSteps);
  const trajrt::Scene scene = owned.scene();
  trajrt::PredictorOptions options;
  options.max_agents = agents;
  options.threads = static_cast<int>(state.range(1));
  options.max_samples = 0;
  auto predictor = trajrt::Predictor::create(model, options);
  if (!predictor.ok()) return state.SkipWithError(predictor.status().message().c_str());
  trajrt::Prediction out = (*predictor)->make_prediction();
  const trajrt::PredictRequest request = modes_request();
  int t = 10;
  for (auto _ : state) {
    if (t == kSteps) t = 10;
    trajrt::Status s = (*predictor)->predict(scene, t++, request, out);
    if (!s.ok()) return state.SkipWithError(s.message().c_str());
    benchmark::DoNotOptimize(out.most_likely(0));
  }
  state.counters["agents"] = static_cast<double>(agents);
}

}  // namespace

// Args: {agents, decoder threads}.
// One line reads as the list it is:
// clang-format off
#define TRAJRT_ONLINE_ARGS ->ArgNames({"agents", "threads"})->Args({1, 1})->Args({1, 2})->Args({10, 1})->Args({10, 2})->Args({50, 1})->Args({50, 2})
// clang-format on
BENCHMARK_CAPTURE(BM_Online, window, trajrt::OnlineEncoder::window)
TRAJRT_ONLINE_ARGS->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Online, incremental, trajrt::OnlineEncoder::incremental)
TRAJRT_ONLINE_ARGS->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Offline) TRAJRT_ONLINE_ARGS->UseRealTime()->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
