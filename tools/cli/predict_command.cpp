// trajrt predict --model M.trajrt --data FILE --t T [--derivative central|causal] [--top N] [--json]
// Predicts every agent present at step T of a raw ETH/UCY scene, of a JSON scene
// (docs/scene_format.md, chosen by the .json extension) or of a scene of a
// Trajectron++ processed environment (.pkl). Others script against the --json
// output: keep it stable.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string>
#include <vector>

#include "arg_parser.h"
#include "commands.h"
#include "eth_ucy_reader.h"
#include "online_predict.h"
#include "precision_flag.h"
#include "scene_file.h"
#include "scene_model_check.h"
#include "trajrt/predictor.h"

namespace trajrt::cli {
namespace {

void print_help(std::ostream& os) {
  os << "usage: trajrt predict --model M.trajrt --data FILE --t T [--derivative central|causal] [--top N]\n"
        "                      [--scene I] [--deadline-us D] [--precision fp32|bf16] [--json]\n"
        "\n"
        "Reads a scene and predicts every agent present at step T with at least the model's\n"
        "minimum history: the most likely path (argmax z, GMM mode) and one path per latent\n"
        "mode with its probability p(z|x), in the scene's world frame (metres). FILE is\n"
        "either a JSON scene (name ending in .json; dt, agents with their states, optional\n"
        "map; see docs/scene_format.md) or a raw ETH/UCY tracker file (frame id, track id,\n"
        "x, y; every 10th frame is one step; positions centred on the scene mean), or a\n"
        "Trajectron++ processed environment (name ending in .pkl, as process_data.py writes\n"
        "it; read by a restricted pickle reader, states as stored there).\n"
        "With N > 1 latents the modes are the K^N joint ones, p their product of the\n"
        "per-latent p(z|x) (\"latent_pz\", [N][K], in --json). A model with Linear dynamics\n"
        "predicts velocities (m/s, world axes), not positions: its paths are velocities\n"
        "(\"paths\": \"velocity\" in --json, \"position\" otherwise).\n"
        "\n"
        "  --model M          the converted model\n"
        "  --data FILE        FILE.json scene, FILE.pkl environment, or raw ETH/UCY tracker file\n"
        "  --scene I          .pkl only: the environment's scene to predict (default 0)\n"
        "  --t T              scene timestep to predict from\n"
        "  --derivative D     raw ETH/UCY files only (JSON and .pkl carry their states): central (np.gradient, what "
        "the released\n"
        "                     weights expect; default) or causal (backward differences, the\n"
        "                     only one possible online)\n"
        "  --online MODE      stream the steps up to T through the online predictor: window\n"
        "                     (equals offline) or incremental (Trajectron++'s online mode); with\n"
        "                     --derivative causal the stream carries positions only\n"
        "  --top N            modes listed per agent in the text output (default 3)\n"
        "  --prune-mass E     decode only the latent modes holding 1 - E of p(z|x); the others\n"
        "                     get p 0 and traj null, and each agent \"kept_modes\", \"dropped_mass\"\n"
        "  --prune-topk K     decode at most the K most probable latent modes (argmax z always)\n"
        "  --deadline-us D    a time budget for the call: the most-likely path always, then modes\n"
        "                     by p(z|x) until D us have passed; the others as pruned, and each agent\n"
        "                     also \"covered_mass\", the p(z|x) mass of the modes held\n"
        "  --precision P      fp32 (default) or bf16: the decoder's recurrent product in bf16\n"
        "                     (docs/results/bf16.md; fp32, with a notice, where the CPU lacks avx512_bf16)\n"
        "  --json             last line: {\"t\": T, \"agents\": [{\"id\", \"type\", \"ml\": [[x, y], ...],\n"
        "                     \"modes\": [{\"p\", \"traj\"}, ...]}, ...]} (modes in latent order)\n"
        "  --help             show this help\n";
}

void print_path(const float* p, int horizon) {
  for (int k = 0; k < horizon; ++k) std::printf(" (%.2f, %.2f)", p[2 * k], p[2 * k + 1]);
  std::printf("\n");
}

void print_agent_text(const AgentTrack& track, const Prediction& out, size_t a, int top, bool velocities) {
  const int K = out.num_modes(), PH = out.horizon();
  const int z = out.agent(a).most_likely_z;
  std::printf("agent %s (%.*s)%s\n  most likely  z=%-2d p=%.3f:", std::string(track.id).c_str(),
              static_cast<int>(track.type.size()), track.type.data(),
              velocities ? ", paths are velocities (m/s): Linear dynamics" : "", z, out.pz(a)[z]);
  print_path(out.most_likely(a), PH);
  std::vector<int> order(static_cast<size_t>(K));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return out.pz(a)[x] > out.pz(a)[y]; });
  for (int i = 0; i < std::min(top, out.num_kept_modes(a)); ++i) {
    std::printf("  mode %-2d      p=%.3f:", order[static_cast<size_t>(i)], out.pz(a)[order[static_cast<size_t>(i)]]);
    print_path(out.mode(a, order[static_cast<size_t>(i)]), PH);
  }
}

constexpr UsageErrors kUsageErrors{{"unexpected argument '{arg}'", true}, {}, {}, {"{arg} needs a value"}};
constexpr const char* kNotCount = "{arg} needs a non-negative integer, got '{value}'";
constexpr long kMaxCount = 100000000;

int run(int argc, char** argv) {
  std::string model_path, data_path, derivative_arg = "central", online_arg, precision_arg = "fp32";
  long t = -1, scene_index = 0, top = 3, prune_topk = 0, deadline_us = 0;
  double prune_mass = 0;
  bool json = false, have_t = false, have_derivative = false, have_scene = false;
  ArgParser args("predict", print_help, kUsageErrors);
  args.flag("--json", json);
  args.text("--model", model_path);
  args.text("--data", data_path);
  args.text("--derivative", derivative_arg, &have_derivative);
  args.text("--online", online_arg);
  args.text("--precision", precision_arg);
  args.integer("--t", t, 0, kMaxCount, kNotCount, &have_t);
  args.integer("--top", top, 0, kMaxCount, kNotCount);
  args.integer("--scene", scene_index, 0, kMaxCount, kNotCount, &have_scene);
  args.integer("--prune-topk", prune_topk, 0, kMaxCount, kNotCount);
  args.integer("--deadline-us", deadline_us, 0, kMaxCount, kNotCount);
  args.fraction("--prune-mass", prune_mass, "{arg} needs a number in [0, 1), got '{value}'");
  if (auto exit = args.parse(argc, argv)) return *exit;
  data::Derivative derivative;
  if (model_path.empty() || data_path.empty() || !have_t) {
    std::cerr << "trajrt predict: --model, --data and --t are required\n";
    return kExitUsage;
  }
  if (!data::parse_derivative(derivative_arg, derivative)) {
    std::cerr << "trajrt predict: --derivative must be central or causal, got '" << derivative_arg << "'\n";
    return kExitUsage;
  }
  Precision precision = Precision::fp32;
  if (!parse_precision_flag("predict", precision_arg, &precision)) return kExitUsage;
  OnlineEncoder online_mode = OnlineEncoder::window;
  if (!online_arg.empty() && !parse_online_encoder(online_arg, online_mode)) {
    std::cerr << "trajrt predict: --online must be window or incremental, got '" << online_arg << "'\n";
    return kExitUsage;
  }
  auto model = Model::load(model_path);
  if (!model.ok()) {
    std::cerr << "trajrt predict: " << model.status() << "\n";
    return kExitUsage;
  }
  const data::SceneFileKind kind = data::scene_file_kind(data_path);
  if (kind != data::SceneFileKind::raw && have_derivative) {
    std::cerr << "trajrt predict: --derivative applies to raw ETH/UCY files; a "
              << (kind == data::SceneFileKind::json ? "JSON scene" : "Trajectron++ pickle") << " carries its states\n";
    return kExitUsage;
  }
  if (kind != data::SceneFileKind::pickle && have_scene) {
    std::cerr << "trajrt predict: --scene picks a scene of a .pkl environment\n";
    return kExitUsage;
  }
  auto scene = data::read_scene_file(data_path, derivative, (*model)->environment.dt, data::pedestrian_state(**model),
                                     static_cast<size_t>(scene_index));
  if (!scene.ok()) {
    std::cerr << "trajrt predict: " << scene.status() << "\n";
    return kExitUsage;
  }
  if (t >= scene->timesteps) {
    std::cerr << "trajrt predict: --t " << t << " is past the scene's last timestep " << scene->timesteps - 1 << "\n";
    return kExitUsage;
  }
  // Legal but most likely a mistake (another dt, other statistics): said, then predicted.
  for (const std::string& w : data::scene_model_mismatches(**model, *scene))
    std::cerr << "trajrt predict: warning: " << w << "\n";
  PredictorOptions options;
  options.max_agents = std::max<size_t>(scene->agents.size(), 1);
  options.max_neighbors = options.max_agents;
  options.max_samples = 0;
  options.precision = precision;
  auto predictor = Predictor::create(*model, options);
  if (!predictor.ok()) {
    std::cerr << "trajrt predict: " << predictor.status() << "\n";
    return kExitUsage;
  }
  print_precision_note("predict", **predictor);
  Prediction out = (*predictor)->make_prediction();
  PredictRequest request;
  request.all_modes = true;
  request.prune_mass = prune_mass;
  request.prune_topk = static_cast<int>(std::min<long>(prune_topk, 1 << 20));
  request.deadline_us = deadline_us;
  const bool pruning = prune_mass > 0 || prune_topk > 0 || deadline_us > 0;
  Scene view = scene->scene();
  std::unique_ptr<OnlinePredictor> online;  // --online: its scene view names the predicted agents
  Status s = online_arg.empty()
                 ? (*predictor)->predict(view, static_cast<int>(t), request, out)
                 : cli::stream_and_predict(*model, view, static_cast<int>(t), online_mode,
                                           kind == data::SceneFileKind::raw && derivative == data::Derivative::causal,
                                           precision, request, online, out);
  if (s.ok() && online) view = online->scene_view();
  if (!s.ok()) {
    std::cerr << "trajrt predict: " << s << "\n";
    return kExitUsage;
  }

  const int K = out.num_modes(), PH = out.horizon();
  auto path = [&](const float* p) {
    nlohmann::json j = nlohmann::json::array();
    for (int k = 0; k < PH; ++k) j.push_back({p[2 * k], p[2 * k + 1]});
    return j;
  };
  nlohmann::json result = {{"t", t}, {"agents", nlohmann::json::array()}};
  for (size_t a = 0; a < out.num_agents(); ++a) {
    const AgentTrack& track = view.agents[out.agent(a).scene_index];
    const AgentModel& am = (*model)->graph().agents[static_cast<size_t>(out.agent(a).agent_type)];
    // A Linear model's decoder output is the prediction itself: its paths are velocities.
    const bool velocities = am.dynamics.kind == DynamicsKind::Linear;
    nlohmann::json agent = {{"id", std::string(track.id)},
                            {"type", std::string(track.type)},
                            {"ml", path(out.most_likely(a))},
                            {"modes", nlohmann::json::array()},
                            {"paths", velocities ? "velocity" : "position"}};
    // p(z|x) per latent [N][K]; each mode's "p" is its joint probability prod_n pz[n][k_n].
    nlohmann::json latent_pz = nlohmann::json::array();
    for (int n = 0; n < out.latent_n(); ++n)
      latent_pz.push_back(
          std::vector<float>(out.latent_pz(a) + n * out.latent_k(), out.latent_pz(a) + (n + 1) * out.latent_k()));
    agent["latent_pz"] = latent_pz;
    for (int k = 0; k < K; ++k)
      agent["modes"].push_back(
          {{"p", out.pz(a)[k]}, {"traj", out.mode_kept(a, k) ? path(out.mode(a, k)) : nlohmann::json(nullptr)}});
    if (pruning) {
      agent["kept_modes"] = out.num_kept_modes(a);
      agent["dropped_mass"] = out.dropped_mass(a);
      if (deadline_us > 0) agent["covered_mass"] = out.covered_mass(a);
    }
    result["agents"].push_back(agent);
    if (!json) print_agent_text(track, out, a, static_cast<int>(top), velocities);
  }
  if (json) std::cout << result.dump() << "\n";
  return kExitOk;
}

}  // namespace

const Command kPredictCommand{"predict", "predict every agent of a scene (JSON, raw ETH/UCY or .pkl) at one step", run,
                              print_help};

}  // namespace trajrt::cli
