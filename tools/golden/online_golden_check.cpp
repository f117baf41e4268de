#include "online_golden_check.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>

#include "field_table.h"
#include "json_array.h"
#include "trajrt/scene_inputs.h"

namespace trajrt::golden {
namespace {

using nlohmann::json;

Result<OnlineGoldenFile> load_unchecked(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::IoError("cannot open golden file " + path);
  json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return Status::InvalidArgument(path + ": not a JSON object");
  OnlineGoldenFile g;
  g.path = path;
  g.format = j.value("format", "");
  if (g.format != "tpp-online-golden-1")
    return Status::InvalidArgument(path + ": format '" + g.format + "' is not tpp-online-golden-1");
  g.model = j.value("model", "");
  g.derivative = j.value("derivative", "");
  g.prediction_horizon = j.value("prediction_horizon", 0);
  if (j.contains("stream") && j["stream"].is_object()) {
    g.first_t = j["stream"].value("first_t", 0);
    g.last_t = j["stream"].value("last_t", -1);
  }
  TRAJRT_RETURN_IF_ERROR(read_golden_scene(j, path, g));
  auto edges = [&](const json& e, std::map<std::string, GoldenNeighbors>& out, const std::string& what) -> Status {
    if (!e.is_object()) return Status::Ok();
    for (auto it = e.begin(); it != e.end(); ++it) {
      GoldenNeighbors nb;
      for (const json& id : it.value().value("ids", json::array())) nb.ids.push_back(id.get<std::string>());
      TRAJRT_RETURN_IF_ERROR(flatten_json_array(it.value().value("edge_scaling", json()), nb.edge_scaling, what));
      out[it.key()] = std::move(nb);
    }
    return Status::Ok();
  };
  for (const json& s : j.value("steps", json::array())) {
    OnlineStep step;
    step.t = s.value("t", 0);
    for (const json& n : s.value("nodes", json::array())) {
      OnlineRecord r;
      r.id = n.value("id", "");
      r.type = n.value("type", "");
      r.history_len = n.value("history_len", 0);
      r.lstm_steps = n.value("lstm_steps", 0);
      const std::string what = "step t=" + std::to_string(step.t) + " node " + r.id;
      TRAJRT_RETURN_IF_ERROR(flatten_json_array(n.value("ml", json()), r.ml, what + " ml"));
      TRAJRT_RETURN_IF_ERROR(flatten_json_array(n.value("modes", json()), r.modes, what + " modes"));
      TRAJRT_RETURN_IF_ERROR(flatten_json_array(n.value("pz", json()), r.pz, what + " pz"));
      TRAJRT_RETURN_IF_ERROR(flatten_json_array(n.value("offline_ml", json()), r.offline_ml, what + " offline_ml"));
      TRAJRT_RETURN_IF_ERROR(
          flatten_json_array(n.value("offline_modes", json()), r.offline_modes, what + " offline_modes"));
      TRAJRT_RETURN_IF_ERROR(flatten_json_array(n.value("offline_pz", json()), r.offline_pz, what + " offline_pz"));
      for (auto [key, out] : {std::pair<const char*, Array*>{"ml_f64", &r.ml_f64},
                              {"modes_f64", &r.modes_f64},
                              {"offline_ml_f64", &r.offline_ml_f64},
                              {"offline_modes_f64", &r.offline_modes_f64}})
        TRAJRT_RETURN_IF_ERROR(flatten_json_array(n.value(key, json()), *out, what + " " + key));
      TRAJRT_RETURN_IF_ERROR(edges(n.value("online_edges", json()), r.online_edges, what + " online_edges"));
      if (n.contains("online_edge_lstm_steps") && n["online_edge_lstm_steps"].is_object())
        for (auto it = n["online_edge_lstm_steps"].begin(); it != n["online_edge_lstm_steps"].end(); ++it)
          r.online_edge_lstm_steps[it.key()] = it.value().get<int>();
      step.nodes.push_back(std::move(r));
    }
    g.steps.push_back(std::move(step));
  }
  g.map.data = g.map_data.data();
  return g;
}

}  // namespace

std::vector<FrameAgent> OnlineGoldenFile::frame(int t) const {
  std::vector<FrameAgent> out;
  for (const GoldenNode& n : nodes) {
    const int rows = n.state_dim ? static_cast<int>(n.states.size() / static_cast<size_t>(n.state_dim)) : 0;
    if (t < n.first_timestep || t >= n.first_timestep + rows) continue;
    FrameAgent a;
    a.id = n.id;
    a.type = n.type;
    a.state = &n.states[static_cast<size_t>(t - n.first_timestep) * static_cast<size_t>(n.state_dim)];
    a.state_dim = n.state_dim;
    a.is_robot = n.is_robot;
    out.push_back(a);
  }
  return out;
}

Result<OnlineGoldenFile> OnlineGoldenFile::load(const std::string& path) {
  try {
    return load_unchecked(path);
  } catch (const std::exception& e) {
    return Status::InvalidArgument(path + ": " + e.what());
  }
}

std::string golden_format(const std::string& path) {
  // The format key comes first in every golden file; read a prefix, not the whole file.
  std::ifstream in(path);
  if (!in) return "";
  std::string head(4096, '\0');
  in.read(&head[0], static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  const size_t k = head.find("\"format\"");
  if (k == std::string::npos) return "";
  const size_t q1 = head.find('"', head.find(':', k) + 1);
  const size_t q2 = q1 == std::string::npos ? q1 : head.find('"', q1 + 1);
  return q2 == std::string::npos ? "" : head.substr(q1 + 1, q2 - q1 - 1);
}

Result<CheckResult> check_online_golden(const std::shared_ptr<const Model>& model, const OnlineGoldenFile& golden,
                                        const char* kernel_path) {
  OnlineOptions options;
  options.encoder = OnlineEncoder::incremental;
  options.max_agents = std::max<size_t>(golden.nodes.size(), 1);
  options.max_neighbors = options.max_agents;
  options.max_samples = 0;
  options.kernel_path = kernel_path;
  auto online = OnlinePredictor::create(model, options);
  if (!online.ok()) return online.status().with_context(golden.path);
  OnlinePredictor& op = **online;
  if (golden.has_map) op.set_map(&golden.map);
  Prediction pred = op.make_prediction();
  PredictRequest request;
  request.most_likely = true;
  request.all_modes = true;
  SceneInputs inputs(*model);
  NeighborGrid grid;  // the neighbour sets are checked as the online encoder finds them
  grid.reserve(options.max_agents, inputs.grid_steps());

  FieldTable fields({{"pz", 1e-5},
                     {"ml", 1e-4},
                     {"modes", 1e-4},
                     {"ml_f64", kUnicycleTolerance},
                     {"modes_f64", kUnicycleTolerance},
                     {"predicted_nodes", 0},
                     {"lstm_steps", 0},
                     {"edge_lstm_steps", 0},
                     {"neighbor_ids", 0},
                     {"edge_scaling", 1e-6}});
  size_t records = 0;
  std::vector<size_t> idx(options.max_agents);
  std::vector<float> scaling(options.max_agents);
  std::vector<int> type_of(options.max_agents);
  for (const OnlineStep& step : golden.steps) {
    const std::vector<FrameAgent> frame = golden.frame(step.t);
    Status s = op.step(step.t, Frame{frame.data(), frame.size()});
    if (!s.ok()) return s.with_context(golden.path + " t=" + std::to_string(step.t));
    s = op.predict(request, pred);
    if (!s.ok()) return s.with_context(golden.path + " t=" + std::to_string(step.t));
    const std::string at_step = "t=" + std::to_string(step.t);
    std::set<std::string> ours, theirs;
    for (size_t a = 0; a < pred.num_agents(); ++a) ours.insert(std::string(op.agent_id(pred.agent(a).scene_index)));
    for (const OnlineRecord& r : step.nodes) theirs.insert(r.id);
    fields.count_mismatch("predicted_nodes", ours != theirs, at_step);
    const Scene view = op.scene_view();
    inputs.index(view, step.t, grid);
    for (size_t k = 0; k < view.num_agents; ++k) {
      type_of[k] = -1;
      for (size_t e = 0; e < model->environment.node_types.size(); ++e)
        if (model->environment.node_types[e].name == view.agents[k].type) type_of[k] = static_cast<int>(e);
    }
    for (const OnlineRecord& r : step.nodes) {
      ++records;
      const std::string at = at_step + " node " + r.id;
      size_t slot = pred.num_agents();
      for (size_t a = 0; a < pred.num_agents(); ++a)
        if (op.agent_id(pred.agent(a).scene_index) == r.id) slot = a;
      if (slot == pred.num_agents()) continue;  // counted in predicted_nodes
      const size_t vi = pred.agent(slot).scene_index;
      const int agent = pred.agent(slot).agent_type;
      const AgentModel& am = model->graph().agents[static_cast<size_t>(agent)];
      // Vehicles (Unicycle) are judged by the float64 twins, as offline (golden_check.h).
      const bool unicycle = am.dynamics.kind == DynamicsKind::Unicycle;
      if (unicycle && (r.ml_f64.empty() || (!r.modes.empty() && r.modes_f64.empty())))
        return Status::InvalidArgument(golden.path + ": " + at +
                                       " is a Unicycle record without the float64 twins ml_f64 / modes_f64 "
                                       "(GOLDEN_FORMAT_ONLINE.md) that its trajectories are judged by");
      const Array& ml = unicycle ? r.ml_f64 : r.ml;
      const Array& modes = unicycle ? r.modes_f64 : r.modes;
      const char* sfx = unicycle ? "_f64" : "";
      // p(z|x) per latent, [N][K] (the golden's pz is [K] for N = 1).
      for (size_t k = 0; k < r.pz.data.size() && k < static_cast<size_t>(pred.latent_n() * pred.latent_k()); ++k)
        fields.compare("pz", pred.latent_pz(slot)[k], r.pz.data[k], at);
      compare_paths(fields, pred, slot, ml, modes, sfx, at);
      fields.count_mismatch("lstm_steps", op.history_lstm_steps(vi) != r.lstm_steps, at);
      bool edges_same = true;
      for (size_t e = 0; e < am.edge_types.size(); ++e) {
        // Listed: the edge types in the node model's Counter now (with neighbours).
        auto it = r.online_edge_lstm_steps.find(am.edge_types[e].name);
        if (it != r.online_edge_lstm_steps.end()) edges_same = edges_same && op.edge_lstm_steps(vi, e) == it->second;
        // The online scene graph: neighbours and their scaling, as sets (the original's
        // order comes from hashing node objects; it only changes summation order).
        const size_t n = inputs.neighbors(view, type_of.data(), vi, agent, static_cast<int>(e), step.t, idx.data(),
                                          scaling.data(), idx.size(), &grid);
        auto nb = r.online_edges.find(am.edge_types[e].name);
        const size_t expect_n = nb == r.online_edges.end() ? 0 : nb->second.ids.size();
        bool same = n == expect_n && (n > 0) == (it != r.online_edge_lstm_steps.end());
        for (size_t k = 0; same && k < n; ++k) {
          const auto& ids = nb->second.ids;
          const auto pos = std::find(ids.begin(), ids.end(), view.agents[idx[k]].id);
          same = pos != ids.end();
          const size_t m = same ? static_cast<size_t>(pos - ids.begin()) : 0;
          if (same && m < nb->second.edge_scaling.data.size())
            fields.compare("edge_scaling", scaling[k], nb->second.edge_scaling.data[m], at);
        }
        fields.count_mismatch("neighbor_ids", !same, at + " " + am.edge_types[e].name);
      }
      fields.count_mismatch("edge_lstm_steps", !edges_same, at);
    }
  }
  CheckResult result;
  result.model = golden.model;
  result.golden = golden.path;
  result.kernel_path = "online incremental";
  result.cases = records;
  result.fields = fields.take();
  return result;
}

}  // namespace trajrt::golden
