// trajrt bench --model M.trajrt --agents N --output ml|modes|samples [--samples 20]
//              [--threads T] [--iterations K] [--data FILE --t T] [--kernels P] [--json]
// Latency of whole predict() calls (scene graph included). Others script against
// the --json output: keep it stable.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.h"
#include "eth_ucy_reader.h"
#include "synthetic_scene.h"
#include "trajrt/predictor.h"

namespace trajrt::cli {
namespace {

void print_help(std::ostream& os) {
  os << "usage: trajrt bench --model M.trajrt --agents N --output ml|modes|samples [--samples S]\n"
        "                    [--threads T] [--iterations K] [--data FILE --t T] [--kernels P]\n"
        "                    [--prune-mass EPS] [--prune-topk K] [--json]\n"
        "\n"
        "Times predict() end to end (scene graph, encoders, decoder rollout, dynamics) on a\n"
        "deterministic synthetic scene of N pedestrians with neighbours, or on --data FILE at\n"
        "--t T. Warms up, then prints the median and p99 latency per call and per agent.\n"
        "\n"
        "  --model M       the converted model\n"
        "  --agents N      pedestrians in the synthetic scene (default 10)\n"
        "  --data FILE     time a raw ETH/UCY scene instead, at --t T\n"
        "  --t T           the timestep of --data to predict\n"
        "  --output O      ml (most likely only), modes (all 25 latent modes), samples\n"
        "  --samples S     samples per agent with --output samples (default 20)\n"
        "  --threads T     decoder worker threads (default 1)\n"
        "  --iterations K  timed calls (default 200; warm-up is a tenth of that, at least 5)\n"
        "  --kernels P     force a kernel path (avx512, avx2, scalar)\n"
        "  --prune-mass E  (modes) decode only the latent modes holding 1 - E of p(z|x)\n"
        "  --prune-topk K  (modes) decode at most the K most probable latent modes\n"
        "  --json          last line: {\"median_us\", \"p99_us\", \"median_us_per_agent\", \"agents\",\n"
        "                  \"threads\", \"kernel_path\", \"output\", \"iterations\", \"prune_mass\", \"prune_topk\"}\n"
        "  --help          show this help\n";
}

int run(int argc, char** argv) {
  std::string model_path, output = "modes", data_path, kernels;
  long agents = 10, samples = 20, threads = 1, iterations = 200, t = -1, prune_topk = 0;
  double prune_mass = 0;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      print_help(std::cout);
      return kExitOk;
    }
    if (arg == "--json") {
      json = true;
      continue;
    }
    if (i + 1 >= argc) {
      std::cerr << "trajrt bench: " << arg << " needs a value\n";
      return kExitUsage;
    }
    const std::string v = argv[++i];
    auto number = [&](long& out, long lo, long hi) {
      char* end = nullptr;
      out = std::strtol(v.c_str(), &end, 10);
      if (!end || *end || out < lo || out > hi) {
        std::cerr << "trajrt bench: " << arg << " needs an integer in " << lo << ".." << hi << "\n";
        return false;
      }
      return true;
    };
    if (arg == "--model") model_path = v;
    else if (arg == "--output") output = v;
    else if (arg == "--data") data_path = v;
    else if (arg == "--kernels") kernels = v;
    else if (arg == "--agents") { if (!number(agents, 1, 100000)) return kExitUsage; }
    else if (arg == "--samples") { if (!number(samples, 1, 100000)) return kExitUsage; }
    else if (arg == "--threads") { if (!number(threads, 1, 64)) return kExitUsage; }
    else if (arg == "--iterations") { if (!number(iterations, 1, 10000000)) return kExitUsage; }
    else if (arg == "--t") { if (!number(t, 0, 100000000)) return kExitUsage; }
    else if (arg == "--prune-topk") { if (!number(prune_topk, 0, 1000)) return kExitUsage; }
    else if (arg == "--prune-mass") {
      char* end = nullptr;
      prune_mass = std::strtod(v.c_str(), &end);
      if (!end || *end || prune_mass < 0 || prune_mass >= 1) {
        std::cerr << "trajrt bench: --prune-mass needs a number in [0, 1)\n";
        return kExitUsage;
      }
    }
    else {
      std::cerr << "trajrt bench: unknown option '" << arg << "'\n";
      return kExitUsage;
    }
  }
  if (model_path.empty() || (output != "ml" && output != "modes" && output != "samples") ||
      (!data_path.empty() && t < 0)) {
    std::cerr << "trajrt bench: --model is required, --output is ml|modes|samples, --data needs --t\n";
    return kExitUsage;
  }
  auto model = Model::load(model_path);
  if (!model.ok()) {
    std::cerr << "trajrt bench: " << model.status() << "\n";
    return kExitUsage;
  }
  data::OwnedScene scene;
  int at = 8;
  if (data_path.empty()) {
    scene = data::synthetic_pedestrian_scene(static_cast<size_t>(agents), 9, (*model)->environment.dt);
  } else {
    auto s = data::read_eth_ucy(data_path, data::Derivative::central, (*model)->environment.dt);
    if (!s.ok()) {
      std::cerr << "trajrt bench: " << s.status() << "\n";
      return kExitUsage;
    }
    scene = std::move(s).value();
    at = static_cast<int>(t);
  }
  PredictorOptions o;
  o.max_agents = std::max<size_t>(scene.agents.size(), 1);
  o.max_neighbors = o.max_agents;
  o.max_samples = static_cast<int>(samples);
  o.threads = static_cast<int>(threads);
  o.kernel_path = kernels.empty() ? nullptr : kernels.c_str();
  auto predictor = Predictor::create(*model, o);
  if (!predictor.ok()) {
    std::cerr << "trajrt bench: " << predictor.status() << "\n";
    return kExitUsage;
  }
  Prediction out = (*predictor)->make_prediction();
  PredictRequest request;
  request.most_likely = true;
  request.all_modes = output == "modes";
  request.num_samples = output == "samples" ? static_cast<int>(samples) : 0;
  request.prune_mass = prune_mass;
  request.prune_topk = static_cast<int>(prune_topk);
  const Scene view = scene.scene();
  const long warmup = std::max(5L, iterations / 10);
  std::vector<double> us;
  us.reserve(static_cast<size_t>(iterations));
  for (long i = 0; i < warmup + iterations; ++i) {
    request.seed = static_cast<uint64_t>(i);
    const auto a = std::chrono::steady_clock::now();
    Status s = (*predictor)->predict(view, at, request, out);
    const auto b = std::chrono::steady_clock::now();
    if (!s.ok()) {
      std::cerr << "trajrt bench: " << s << "\n";
      return kExitUsage;
    }
    if (i >= warmup) us.push_back(std::chrono::duration<double, std::micro>(b - a).count());
  }
  std::sort(us.begin(), us.end());
  const double median = us[us.size() / 2];
  const double p99 = us[std::min(us.size() - 1, static_cast<size_t>(0.99 * static_cast<double>(us.size())))];
  const size_t n = std::max<size_t>(out.num_agents(), 1);
  std::printf("%zu agents, output %s, %ld threads, kernels %s: median %.1f us (%.1f us/agent), p99 %.1f us "
              "(p99/median %.2f), %zu calls\n",
              out.num_agents(), output.c_str(), threads, (*predictor)->kernel_path(), median,
              median / static_cast<double>(n), p99, p99 / median, us.size());
  if (json) {
    nlohmann::ordered_json j{{"median_us", median},
                             {"p99_us", p99},
                             {"median_us_per_agent", median / static_cast<double>(n)},
                             {"agents", out.num_agents()},
                             {"threads", threads},
                             {"kernel_path", (*predictor)->kernel_path()},
                             {"output", output},
                             {"iterations", us.size()},
                             {"prune_mass", prune_mass},
                             {"prune_topk", prune_topk}};
    std::cout << j.dump() << "\n";
  }
  return kExitOk;
}

}  // namespace

const Command kBenchCommand{"bench", "latency of predict() on a synthetic or real scene", run, print_help};

}  // namespace trajrt::cli
