// trajrt bench --model M.trajrt --agents N --output ml|modes|samples [--samples 20]
//              [--threads T] [--iterations K] [--data FILE --t T] [--kernels P] [--json]
//              [--deadline-us D] [--dump-inputs FILE]
// Latency of whole predict() calls (scene graph included). Others script against
// the --json output: keep it stable.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "arg_parser.h"
#include "commands.h"
#include "eth_ucy_reader.h"
#include "fma_peak.h"
#include "precision_flag.h"
#include "synthetic_scene.h"
#include "thread_cpu_clocks.h"
#include "trajrt/graph_flops.h"
#include "trajrt/predictor.h"
#include "trajrt/scene_inputs.h"

namespace trajrt::cli {
namespace {

// --dump-inputs FILE: the encoder inputs of every predicted agent at the predicted
// timestep, built with SceneInputs::encoder_inputs as predict() builds them, plus
// trajrt's own outputs for them (one extra predict() with all modes), so that other
// engines (bench/side_by_side.sh) run on exactly these inputs and are checked
// against trajrt. Format "trajrt-bench-inputs-1": one line of JSON (the header,
// with each tensor's name, dtype, shape and byte offset into the data), "\n", then
// the raw little-endian tensors (float32, int64 for first_history_index).
struct DumpTensor {
  std::string name;
  std::string dtype;
  std::vector<size_t> shape;
  std::vector<char> bytes;
};

template <typename T>
DumpTensor dump_tensor(std::string name, const char* dtype, std::vector<size_t> shape, const std::vector<T>& v) {
  DumpTensor d{std::move(name), dtype, std::move(shape), std::vector<char>(v.size() * sizeof(T))};
  if (!v.empty()) std::memcpy(d.bytes.data(), v.data(), d.bytes.size());
  return d;
}

int dump_inputs(const std::string& path, const std::string& model_path, const Model& model, Predictor& predictor,
                const PredictorOptions& options, const Scene& scene, int t) {
  if (model.graph().agents.size() != 1 || model.hyperparameters.incl_robot_node ||
      model.graph().agents[0].map_encoder || model.graph().agents[0].dynamics.kind != DynamicsKind::SingleIntegrator) {
    std::cerr << "trajrt bench: --dump-inputs supports models of one single-integrator agent type without "
                 "robot or map (the pedestrian models)\n";
    return kExitUsage;
  }
  const AgentModel& am = model.graph().agents[0];
  const Hyperparameters& h = model.hyperparameters;
  const size_t T = static_cast<size_t>(h.maximum_history_length + 1), D = am.state.size();
  const size_t K = static_cast<size_t>(h.joint_modes()), PH = static_cast<size_t>(h.prediction_horizon);
  const bool has_mask = h.edge_encoding && h.dynamic_edges;

  Prediction out = predictor.make_prediction();
  PredictRequest request;
  request.most_likely = true;
  request.all_modes = true;
  if (Status s = predictor.predict(scene, t, request, out); !s.ok()) {
    std::cerr << "trajrt bench: " << s << "\n";
    return kExitUsage;
  }
  const size_t N = out.num_agents();
  SceneInputs inputs(model);
  std::vector<int> type_of(std::max<size_t>(scene.num_agents, 1), -1);
  std::vector<size_t> id_order(type_of.size());
  int robot = -1;
  if (Status s = inputs.resolve(scene, options, t, type_of.data(), id_order.data(), robot); !s.ok()) {
    std::cerr << "trajrt bench: " << s << "\n";
    return kExitUsage;
  }
  const size_t E = h.edge_encoding ? am.edge_types.size() : 0;
  size_t max_nbr_dim = 1;
  for (const EdgeTypeDef& e : am.edge_types)
    max_nbr_dim = std::max(max_nbr_dim, static_cast<size_t>(e.neighbor_state_dim));
  std::vector<float> history(N * T * D), mask(N, 0.f), position(N * 2), scratch(T * max_nbr_dim);
  std::vector<int64_t> fhi(N);
  std::vector<std::vector<float>> neighbors(E);
  for (size_t e = 0; e < E; ++e) neighbors[e].resize(N * T * static_cast<size_t>(am.edge_types[e].neighbor_state_dim));
  for (size_t a = 0; a < N; ++a) {
    const size_t node = out.agent(a).scene_index;
    float* edge_ptrs[16] = {};
    for (size_t e = 0; e < E && e < 16; ++e)
      edge_ptrs[e] = neighbors[e].data() + a * T * static_cast<size_t>(am.edge_types[e].neighbor_state_dim);
    if (Status s = inputs.encoder_inputs(scene, type_of.data(), node, out.agent(a).agent_type, t, options.max_neighbors,
                                         history.data() + a * T * D, E ? edge_ptrs : nullptr,
                                         has_mask ? &mask[a] : nullptr, scratch.data());
        !s.ok()) {
      std::cerr << "trajrt bench: " << s << "\n";
      return kExitUsage;
    }
    fhi[a] = inputs.first_history_index(scene.agents[node], t);
    const double* cur = SceneInputs::state_at(scene.agents[node], t);
    position[2 * a] = static_cast<float>(cur[0]);
    position[2 * a + 1] = static_cast<float>(cur[1]);
  }
  std::vector<float> pz(N * K), modes(N * K * PH * 2), mus(N * K * PH * 2), log_sigmas(N * K * PH * 2),
      corrs(N * K * PH), ml(N * PH * 2);
  for (size_t a = 0; a < N; ++a) {
    std::memcpy(&pz[a * K], out.pz(a), K * sizeof(float));
    std::memcpy(&ml[a * PH * 2], out.most_likely(a), PH * 2 * sizeof(float));
    for (size_t k = 0; k < K; ++k) {
      std::memcpy(&modes[(a * K + k) * PH * 2], out.mode(a, static_cast<int>(k)), PH * 2 * sizeof(float));
      const ControlGaussian* c = out.mode_controls(a, static_cast<int>(k));
      for (size_t s = 0; s < PH; ++s) {
        const size_t i = (a * K + k) * PH + s;
        mus[2 * i] = c[s].mu[0], mus[2 * i + 1] = c[s].mu[1];
        log_sigmas[2 * i] = c[s].log_sigma[0], log_sigmas[2 * i + 1] = c[s].log_sigma[1];
        corrs[i] = c[s].corr;
      }
    }
  }
  std::vector<DumpTensor> tensors;
  tensors.push_back(dump_tensor("node_history_st", "float32", {N, T, D}, history));
  for (size_t e = 0; e < E; ++e)
    tensors.push_back(dump_tensor(am.edge_types[e].name + "/neighbors_st", "float32",
                                  {N, T, static_cast<size_t>(am.edge_types[e].neighbor_state_dim)}, neighbors[e]));
  if (has_mask) tensors.push_back(dump_tensor("edge_mask", "float32", {N, 1}, mask));
  tensors.push_back(dump_tensor("first_history_index", "int64", {N}, fhi));
  tensors.push_back(dump_tensor("current_position", "float32", {N, 2}, position));
  tensors.push_back(dump_tensor("trajrt/pz", "float32", {N, K}, pz));
  tensors.push_back(dump_tensor("trajrt/modes/positions", "float32", {N, K, PH, 2}, modes));
  tensors.push_back(dump_tensor("trajrt/modes/mus", "float32", {N, K, PH, 2}, mus));
  tensors.push_back(dump_tensor("trajrt/modes/log_sigmas", "float32", {N, K, PH, 2}, log_sigmas));
  tensors.push_back(dump_tensor("trajrt/modes/corrs", "float32", {N, K, PH}, corrs));
  tensors.push_back(dump_tensor("trajrt/ml/positions", "float32", {N, 1, PH, 2}, ml));

  nlohmann::ordered_json header{{"format", "trajrt-bench-inputs-1"},
                                {"model", model_path},
                                {"agent_type", am.node_type},
                                {"agents", N},
                                {"t", t},
                                {"dt", model.environment.dt},
                                {"latent_k", K},
                                {"prediction_horizon", PH},
                                {"kernel_path", predictor.kernel_path()}};
  size_t offset = 0;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const DumpTensor& d : tensors) {
    list.push_back(
        {{"name", d.name}, {"dtype", d.dtype}, {"shape", d.shape}, {"offset", offset}, {"bytes", d.bytes.size()}});
    offset += d.bytes.size();
  }
  header["tensors"] = list;
  std::ofstream f(path, std::ios::binary);
  f << header.dump() << "\n";
  for (const DumpTensor& d : tensors) f.write(d.bytes.data(), static_cast<std::streamsize>(d.bytes.size()));
  f.close();
  if (!f) {
    std::cerr << "trajrt bench: cannot write " << path << "\n";
    return kExitUsage;
  }
  return kExitOk;
}

long minor_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt + u.ru_majflt;
}

// The p(z|x) mass the held modes of one call cover, averaged over its agents (1 for none).
double mean_covered_mass(const Prediction& out) {
  if (out.num_agents() == 0) return 1.0;
  double sum = 0;
  for (size_t a = 0; a < out.num_agents(); ++a) sum += out.covered_mass(a);
  return sum / static_cast<double>(out.num_agents());
}

// The FLOPs of the call that wrote `out`, as the runtime computes them after its load-time
// rewrites (graph_flops.h): per agent its type's encoder and hoisted products, and per
// decoded row (its samples, then its modes: the kept ones, or the most likely alone) the
// rolled-out decoder.
uint64_t call_flops(const Model& model, const Prediction& out, const PredictRequest& request) {
  std::vector<ExecutedFlops> per_type;
  for (const AgentModel& a : model.graph().agents) per_type.push_back(executed_flops(model, a));
  uint64_t flops = 0;
  for (size_t a = 0; a < out.num_agents(); ++a) {
    const uint64_t modes = request.all_modes ? static_cast<uint64_t>(out.num_kept_modes(a)) : 1;
    const uint64_t rows = static_cast<uint64_t>(request.num_samples) + modes;
    flops += per_type[static_cast<size_t>(out.agent(a).agent_type)].per_call(1, rows);
  }
  return flops;
}

// Calls `call` until `span` has passed. On this kind of VM a process's second thread runs
// at about half speed for its first 0.1-0.3 s (measured: 50 agents, 25 modes, 2 threads, 60
// calls: 150-200 us/agent without, 92-96 with 250 ms or more of calls first), so a bench
// timed by call count alone measured a short run's start, not the predictor. The peers'
// timers (bench/side_by_side.py, bench/ort_bench.js) settle the same way.
constexpr std::chrono::milliseconds kSettle{500};

template <class Call>
void settle(std::chrono::milliseconds span, Call call) {
  const auto until = std::chrono::steady_clock::now() + span;
  while (std::chrono::steady_clock::now() < until) call();
}

void print_help(std::ostream& os) {
  os << "usage: trajrt bench --model M.trajrt --agents N --output ml|modes|samples [--samples S]\n"
        "                    [--threads T] [--spin-us U] [--tile-rows R] [--iterations K] [--data FILE --t T]\n"
        "                    [--kernels P] [--prune-mass EPS] [--prune-topk K] [--deadline-us D]\n"
        "                    [--precision fp32|bf16] [--json] [--dump-inputs FILE]\n"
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
        "  --spin-us U     how long an idle decoder thread spins before parking (default 300)\n"
        "  --tile-rows R   rows (agent x mode) one decoder pass holds (PredictorOptions::\n"
        "                  decoder_tile_rows, default 64)\n"
        "  --iterations K  timed calls (default 200; warm-up is 0.5 s of calls, then a tenth of\n"
        "                  K, at least 5)\n"
        "  --kernels P     force a kernel path (avx512, avx2, scalar)\n"
        "  --precision P   fp32 (default) or bf16: the decoder's recurrent product in bf16\n"
        "                  (docs/results/bf16.md; fp32, with a notice, where the CPU lacks avx512_bf16)\n"
        "  --prune-mass E  (modes) decode only the latent modes holding 1 - E of p(z|x)\n"
        "  --prune-topk K  (modes) decode at most the K most probable latent modes\n"
        "  --deadline-us D each call's time budget (PredictRequest::deadline_us): the most-likely\n"
        "                  path always, then modes by p(z|x) until D us after the call began\n"
        "  --json          last line: {\"median_us\", \"p99_us\", \"median_us_per_agent\", \"agents\",\n"
        "                  \"threads\", \"kernel_path\", \"output\", \"iterations\", \"prune_mass\", \"prune_topk\",\n"
        "                  \"precision\" (the one that ran), \"precision_requested\" (--precision)}\n"
        "                  (and \"page_faults\" of the timed calls, \"spin_us\", \"tile_rows\", \"median_cpu_us\" and\n"
        "                  \"median_cpu_us_per_agent\": the CPU time per call of every thread, each read from its own "
        "clock;\n"
        "                  \"kept_modes_mean\" when pruning; \"deadline_us\" and \"covered_mass\", the mean\n"
        "                  over the timed calls of the p(z|x) mass the held modes cover, with --deadline-us;\n"
        "                  the floor: \"fma_peak_gflops\", the fp32 FMA peak on --threads threads, the best\n"
        "                  of samples before and after the timed calls (\"fma_peak_median_gflops\" their median,\n"
        "                  \"fma_peak_path\", \"fma_peak_samples\"),\n"
        "                  \"flops_per_call\" after the load-time rewrites, \"floor_us\" = those FLOPs at that\n"
        "                  peak, \"floor_ratio\" = median_us / floor_us)\n"
        "  --dump-inputs F also write the encoder inputs of every predicted agent (as predict()\n"
        "                  builds them) and trajrt's p(z|x), mode paths and GMMs for them to F\n"
        "                  (a JSON header line, then raw tensors; for bench/side_by_side.sh)\n"
        "  --help          show this help\n";
}

// bench's words since before CLI11, which took every argument but --json for an option
// with a value: an unknown last argument "needs a value".
constexpr UsageErrors kUsageErrors{{"unknown option '{arg}'"}, {"{arg} needs a value"}, {}, {"{arg} needs a value"}};
constexpr const char* kNotInRange = "{arg} needs an integer in {lo}..{hi}";

int run(int argc, char** argv) {
  std::string model_path, output = "modes", data_path, kernels, dump_path, precision_arg = "fp32";
  long agents = 10, samples = 20, threads = 1, iterations = 200, t = -1, prune_topk = 0, spin_us = 300,
       tile_rows = static_cast<long>(PredictorOptions{}.decoder_tile_rows);
  long deadline_us = 0;
  double prune_mass = 0;
  bool json = false;
  ArgParser args("bench", print_help, kUsageErrors);
  args.flag("--json", json);
  args.text("--model", model_path);
  args.text("--output", output);
  args.text("--data", data_path);
  args.text("--kernels", kernels);
  args.text("--precision", precision_arg);
  args.text("--dump-inputs", dump_path);
  args.integer("--agents", agents, 1, 100000, kNotInRange);
  args.integer("--samples", samples, 1, 100000, kNotInRange);
  args.integer("--threads", threads, 1, 64, kNotInRange);
  args.integer("--spin-us", spin_us, 0, 1000000, kNotInRange);
  args.integer("--tile-rows", tile_rows, 1, 65536, kNotInRange);
  args.integer("--iterations", iterations, 1, 10000000, kNotInRange);
  args.integer("--t", t, 0, 100000000, kNotInRange);
  args.integer("--prune-topk", prune_topk, 0, 1000, kNotInRange);
  args.integer("--deadline-us", deadline_us, 0, 1000000000, kNotInRange);
  args.fraction("--prune-mass", prune_mass, "{arg} needs a number in [0, 1)");
  if (auto exit = args.parse(argc, argv)) return *exit;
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
  {
    const double dt = (*model)->environment.dt;
    auto s = data_path.empty()
                 ? data::synthetic_pedestrian_scene(static_cast<size_t>(agents), 9, dt, data::pedestrian_state(**model))
                 : data::read_eth_ucy(data_path, data::Derivative::central, dt, data::pedestrian_state(**model));
    if (!s.ok()) {
      std::cerr << "trajrt bench: " << s.status() << "\n";
      return kExitUsage;
    }
    scene = std::move(s).value();
    if (!data_path.empty()) at = static_cast<int>(t);
  }
  PredictorOptions o;
  o.max_agents = std::max<size_t>(scene.agents.size(), 1);
  o.max_neighbors = o.max_agents;
  o.max_samples = static_cast<int>(samples);
  o.threads = static_cast<int>(threads);
  o.spin_us = static_cast<int>(spin_us);
  o.decoder_tile_rows = static_cast<size_t>(tile_rows);
  o.kernel_path = kernels.empty() ? nullptr : kernels.c_str();
  if (!parse_precision_flag("bench", precision_arg, &o.precision)) return kExitUsage;
  auto predictor = Predictor::create(*model, o);
  if (!predictor.ok()) {
    std::cerr << "trajrt bench: " << predictor.status() << "\n";
    return kExitUsage;
  }
  print_precision_note("bench", **predictor);
  Prediction out = (*predictor)->make_prediction();
  PredictRequest request;
  request.most_likely = true;
  request.all_modes = output == "modes";
  request.num_samples = output == "samples" ? static_cast<int>(samples) : 0;
  request.prune_mass = prune_mass;
  request.prune_topk = static_cast<int>(prune_topk);
  request.deadline_us = deadline_us;
  const Scene view = scene.scene();
  const long warmup = std::max(5L, iterations / 10);
  // Filled (not just reserved) before timing, so the bench's own first touches of it are
  // not counted as the predict path's page faults.
  std::vector<double> us(static_cast<size_t>(iterations), 0.0);
  std::vector<double> cpu_us(us.size(), 0.0);  // process CPU time: what a loaded machine does not inflate by waiting
  // The floor's FMA peak, in the same run: sampled before each of the last warm-up calls
  // and as often after the timed calls, never between timed calls (a probe parks the idle
  // decoder threads, so the call after it would pay their wake-up).
  constexpr long kPeakSamples = 10;
  FmaPeak peak(static_cast<int>(threads));
  long faults_before = 0;  // page faults of the timed calls (the arena is touched at warm-up)
  double covered_sum = 0;  // over the timed calls: each call's mean covered_mass over its agents
  settle(kSettle, [&] { (void)(*predictor)->predict(view, at, request, out); });
  const ThreadCpuClocks cpu_clocks;  // this thread and the decoder's, which live as long as the Predictor
  std::vector<double> cpu_a, cpu_b;
  for (long i = 0; i < warmup + iterations; ++i) {
    if (i == warmup) faults_before = minor_faults();
    request.seed = static_cast<uint64_t>(i);
    if (i < warmup && i >= warmup - kPeakSamples) peak.sample();
    cpu_clocks.read(cpu_a);
    const auto a = std::chrono::steady_clock::now();
    Status s = (*predictor)->predict(view, at, request, out);
    const auto b = std::chrono::steady_clock::now();
    cpu_clocks.read(cpu_b);
    if (!s.ok()) {
      std::cerr << "trajrt bench: " << s << "\n";
      return kExitUsage;
    }
    if (i < warmup) continue;
    us[static_cast<size_t>(i - warmup)] = std::chrono::duration<double, std::micro>(b - a).count();
    cpu_us[static_cast<size_t>(i - warmup)] = ThreadCpuClocks::spent_us(cpu_a, cpu_b);
    covered_sum += mean_covered_mass(out);
  }
  const long page_faults = minor_faults() - faults_before;
  for (long i = 0; i < kPeakSamples; ++i) peak.sample();
  const uint64_t flops = call_flops(**model, out, request);
  const double floor_us = static_cast<double>(flops) / (peak.peak_gflops() * 1e3);
  std::sort(us.begin(), us.end());
  std::sort(cpu_us.begin(), cpu_us.end());
  const double median = us[us.size() / 2];
  const double p99 = us[std::min(us.size() - 1, static_cast<size_t>(0.99 * static_cast<double>(us.size())))];
  const size_t n = std::max<size_t>(out.num_agents(), 1);
  std::printf(
      "%zu agents, output %s, %ld threads, kernels %s, %s: median %.1f us (%.1f us/agent), p99 %.1f us "
      "(p99/median %.2f), %zu calls, %ld page faults; floor %.1f us at %.0f GFLOP/s (median/floor %.2f)\n",
      out.num_agents(), output.c_str(), threads, (*predictor)->kernel_path(), precision_name((*predictor)->precision()),
      median, median / static_cast<double>(n), p99, p99 / median, us.size(), page_faults, floor_us, peak.peak_gflops(),
      median / floor_us);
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
                             {"prune_topk", prune_topk},
                             {"precision", precision_name((*predictor)->precision())},
                             {"precision_requested", precision_arg}};
    j["page_faults"] = page_faults;
    j["spin_us"] = spin_us;
    j["tile_rows"] = tile_rows;
    j["median_cpu_us"] = cpu_us[cpu_us.size() / 2];  // all threads' CPU time per call
    j["median_cpu_us_per_agent"] = cpu_us[cpu_us.size() / 2] / static_cast<double>(n);
    if (prune_mass > 0 || prune_topk > 0) {  // what the pruned calls decoded (last call)
      double kept = 0;
      for (size_t a = 0; a < out.num_agents(); ++a) kept += out.num_kept_modes(a);
      j["kept_modes_mean"] = kept / static_cast<double>(n);
    }
    if (deadline_us > 0) {
      j["deadline_us"] = deadline_us;
      j["covered_mass"] = covered_sum / static_cast<double>(us.size());
    }
    j["fma_peak_gflops"] = peak.peak_gflops();
    j["fma_peak_median_gflops"] = peak.median_gflops();
    j["fma_peak_path"] = peak.kernel_path();
    j["fma_peak_samples"] = peak.samples();
    j["flops_per_call"] = flops;
    j["floor_us"] = floor_us;
    j["floor_ratio"] = median / floor_us;
    std::cout << j.dump() << "\n";
  }
  if (!dump_path.empty()) return dump_inputs(dump_path, model_path, **model, **predictor, o, view, at);
  return kExitOk;
}

}  // namespace

const Command kBenchCommand{"bench", "latency of predict() on a synthetic or real scene", run, print_help};

}  // namespace trajrt::cli
