#include "golden_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "field_table.h"
#include "trajrt/predictor.h"
#include "trajrt/scene_inputs.h"

namespace trajrt::golden {
namespace {

// The fields of a golden check in report order, with their tolerances. Unicycle agents'
// trajectories are judged by the *_f64 fields (see the header).
FieldTable make_fields() {
  return FieldTable({{"x_st", 1e-6},
                     {"states_st", 1e-6},
                     {"edge_scaling", 1e-6},
                     {"neighbor_ids", 0.0},
                     {"x_enc", 1e-5},
                     {"pz", 1e-5},
                     {"ml", 1e-4},
                     {"modes", 1e-4},
                     {"ml_gmm_mus", 1e-4},
                     {"ml_gmm_cov", 1e-4},
                     {"ml_f64", kUnicycleTolerance},
                     {"modes_f64", kUnicycleTolerance},
                     {"ml_gmm_mus_f64", kUnicycleTolerance},
                     {"ml_gmm_cov_f64", kUnicycleTolerance},
                     {"map_encoding", 1e-5},
                     {"robot_future_st", 1e-6},
                     {"map_patch", 1e-4},
                     {"ml_control_mus", 1e-4},
                     {"ml_control_log_sigmas", 1e-4},
                     {"ml_control_corrs", 1e-4}});
}

std::string where(const GoldenCase& c) { return "t=" + std::to_string(c.t) + " node " + c.node_id; }

// The golden trajectories a case's predictions are judged by, and the suffix of their field names.
struct TrajectoryRefs {
  const Array *ml, *modes, *gmm_mus, *gmm_cov;
  const char* suffix;
};

// Unicycle agents are held to the float64 twins; a file without them for such an agent is bad input.
Result<TrajectoryRefs> trajectory_refs(const GoldenFile& golden, const GoldenCase& c, const AgentModel& am,
                                       const std::string& at) {
  if (am.dynamics.kind != DynamicsKind::Unicycle)
    return TrajectoryRefs{&c.ml, &c.modes, &c.ml_gmm_mus, &c.ml_gmm_cov, ""};
  const bool needs_modes = !c.modes.empty(), needs_gmm = !c.ml_gmm_mus.empty();
  if (c.ml_f64.empty() || (needs_modes && c.modes_f64.empty()) || (needs_gmm && c.ml_gmm_f64_mus.empty()))
    return Status::InvalidArgument(golden.path + ": " + at +
                                   " is a Unicycle case without the float64 twins ml_f64 / modes_f64 / ml_gmm_f64 "
                                   "(GOLDEN_FORMAT_NUS.md) that its trajectories are judged by");
  return TrajectoryRefs{&c.ml_f64, &c.modes_f64, &c.ml_gmm_f64_mus, &c.ml_gmm_f64_cov, "_f64"};
}

// ml, modes and the most-likely position GMM (its covariance relative to the step's largest variance).
Status compare_trajectories(const GoldenFile& golden, const GoldenCase& c, const AgentModel& am, const Prediction& pred,
                            size_t slot, const std::string& at, FieldTable& fields) {
  auto refs = trajectory_refs(golden, c, am, at);
  if (!refs.ok()) return refs.status();
  const std::string sfx = refs->suffix;
  compare_paths(fields, pred, slot, *refs->ml, *refs->modes, sfx, at);
  const size_t PH = static_cast<size_t>(pred.horizon());
  const Gaussian2* g = pred.most_likely_distribution(slot);
  for (size_t k = 0; k < refs->gmm_mus->data.size() && k < PH * 2; ++k)
    fields.compare("ml_gmm_mus" + sfx, g[k / 2].mu[k % 2], refs->gmm_mus->data[k], at);
  for (size_t k = 0; k < PH && k * 4 + 3 < refs->gmm_cov->data.size(); ++k) {
    const double* ref = &refs->gmm_cov->data[k * 4];
    const double scale = std::max({std::fabs(ref[0]), std::fabs(ref[3]), 1e-12});
    for (int m = 0; m < 4; ++m) fields.compare("ml_gmm_cov" + sfx, g[k].cov[m], ref[m], at, scale);
  }
  return Status::Ok();
}

}  // namespace

bool CheckResult::ok() const {
  return std::all_of(fields.begin(), fields.end(), [](const FieldResult& f) { return f.ok(); });
}

double FieldResult::p99_error() const {
  if (errors.empty()) return max_error;
  std::vector<double> e = errors;
  const size_t at = std::min(e.size() - 1, static_cast<size_t>(0.99 * static_cast<double>(e.size())));
  std::nth_element(e.begin(), e.begin() + static_cast<long>(at), e.end());
  return e[at];
}

std::string CheckResult::to_text() const {
  std::ostringstream os;
  os << "golden " << golden << " (model " << model << ", " << cases << " cases, kernels " << kernel_path << ")\n";
  char line[256];
  for (const FieldResult& f : fields) {
    std::snprintf(line, sizeof line, "  %-14s max error %-12.3e tolerance %-9.1e %-4s (%zu values; worst %s)\n",
                  f.name.c_str(), f.max_error, f.tolerance, f.ok() ? "ok" : "FAIL", f.compared, f.worst_case.c_str());
    os << line;
    if (precision != "fp32") {
      std::snprintf(line, sizeof line, "  %-14s p99 error %-12.3e (%s)\n", f.name.c_str(), f.p99_error(),
                    precision.c_str());
      os << line;
    }
  }
  os << (ok() ? "all fields within tolerance\n" : "SOME FIELDS EXCEED THEIR TOLERANCE\n");
  return os.str();
}

std::string CheckResult::to_json() const {
  nlohmann::json j;
  j["model"] = model;
  j["golden"] = golden;
  j["cases"] = cases;
  j["kernel_path"] = kernel_path;
  j["precision"] = precision;
  j["ok"] = ok();
  for (const FieldResult& f : fields)
    j["fields"][f.name] = {{"max_error", std::isfinite(f.max_error) ? f.max_error : 1e300},
                           {"tolerance", f.tolerance},
                           {"ok", f.ok()},
                           {"compared", f.compared},
                           {"worst", f.worst_case},
                           {"p99_error", f.p99_error()}};
  return j.dump();
}

Result<CheckResult> check_golden(const std::shared_ptr<const Model>& model, const GoldenFile& golden,
                                 const char* kernel_path, Precision precision) {
  std::vector<AgentTrack> tracks = golden.tracks();
  const Scene scene = golden.scene(tracks);
  PredictorOptions options;
  options.max_agents = std::max<size_t>(tracks.size(), 1);
  options.max_neighbors = std::max<size_t>(tracks.size(), 1);
  options.max_samples = 0;
  options.kernel_path = kernel_path;
  options.precision = precision;
  auto predictor = Predictor::create(model, options);
  if (!predictor.ok()) return predictor.status();
  Prediction pred = (*predictor)->make_prediction();
  SceneInputs inputs(*model);
  NeighborGrid grid;  // the neighbour lists are checked as predict() finds them
  grid.reserve(tracks.size(), inputs.grid_steps());
  std::vector<int> type_of(tracks.size());
  std::vector<size_t> id_order(tracks.size());
  int robot = -1;
  TRAJRT_RETURN_IF_ERROR(
      inputs.resolve(scene, options, SceneInputs::kWholeScene, type_of.data(), id_order.data(), robot)
          .with_context(golden.path));

  std::map<std::string, size_t> index_of;
  for (size_t i = 0; i < tracks.size(); ++i) index_of[golden.nodes[i].id] = i;
  const int T = inputs.history_steps();

  FieldTable fields = make_fields();
  PredictRequest request;
  request.most_likely = true;
  request.all_modes = true;
  request.most_likely_distribution = true;
  request.keep_condition = true;
  std::vector<float> buf;

  for (const GoldenCase& c : golden.cases) {
    auto it = index_of.find(c.node_id);
    if (it == index_of.end())
      return Status::InvalidArgument(golden.path + ": case node " + c.node_id + " is not in the scene");
    const size_t node = it->second;
    const AgentTrack& a = tracks[node];
    int agent = -1;
    for (size_t ai = 0; ai < model->graph().agents.size(); ++ai)
      if (model->graph().agents[ai].node_type == a.type) agent = static_cast<int>(ai);
    if (agent < 0) return Status::InvalidArgument(golden.path + ": the model predicts no " + std::string(a.type));
    const AgentModel& am = model->graph().agents[static_cast<size_t>(agent)];
    const std::string at = where(c);

    // Standardized history.
    if (!c.x_st.empty()) {
      buf.assign(static_cast<size_t>(T * a.state_dim), 0.f);
      inputs.node_history(a, agent, c.t, buf.data());
      if (c.x_st.data.size() != buf.size())
        return Status::InvalidArgument(golden.path + ": " + at + " x_st has " + std::to_string(c.x_st.data.size()) +
                                       " values; the model's history has " + std::to_string(buf.size()));
      for (size_t k = 0; k < buf.size(); ++k) fields.compare("x_st", buf[k], c.x_st.data[k], at);
      fields.count_mismatch("first_history_index", inputs.first_history_index(a, c.t) != c.first_history_index, at);
    }
    // Neighbours per edge type, their standardized histories and edge scaling.
    std::vector<size_t> idx(tracks.size());
    std::vector<float> scaling(tracks.size());
    inputs.index(scene, c.t, grid);
    for (size_t e = 0; e < am.edge_types.size(); ++e) {
      auto nb = c.neighbors.find(am.edge_types[e].name);
      if (nb == c.neighbors.end()) continue;
      const size_t n = inputs.neighbors(scene, type_of.data(), node, agent, static_cast<int>(e), c.t, idx.data(),
                                        scaling.data(), idx.size(), &grid);
      bool same = n == nb->second.ids.size();
      for (size_t k = 0; same && k < n; ++k) same = golden.nodes[idx[k]].id == nb->second.ids[k];
      fields.count_mismatch("neighbor_ids", !same, at + " " + am.edge_types[e].name);
      if (!same) continue;
      const size_t dn = static_cast<size_t>(am.edge_types[e].neighbor_state_dim);
      buf.assign(static_cast<size_t>(T) * dn, 0.f);
      for (size_t k = 0; k < n; ++k) {
        inputs.neighbor_history(a, tracks[idx[k]], agent, static_cast<int>(e), c.t, buf.data());
        const size_t off = k * buf.size();
        if (nb->second.states_st.data.size() >= off + buf.size())
          for (size_t m = 0; m < buf.size(); ++m)
            fields.compare("states_st", buf[m], nb->second.states_st.data[off + m], at);
      }
      if (c.edge_scaling_ids.empty()) {  // pedestrian files: one scaling per listed neighbour
        for (size_t k = 0; k < n && k < nb->second.edge_scaling.data.size(); ++k)
          fields.compare("edge_scaling", scaling[k], nb->second.edge_scaling.data[k], at);
      } else {  // nuScenes files: scaling of every connected agent, ids in edge_scaling_ids
        for (size_t k = 0; k < c.edge_scaling_ids.size() && k < nb->second.edge_scaling.data.size(); ++k) {
          auto other = index_of.find(c.edge_scaling_ids[k]);
          const double s =
              other == index_of.end() ? NAN : inputs.edge_scaling(scene, type_of.data(), node, other->second, c.t);
          fields.compare("edge_scaling", s, nb->second.edge_scaling.data[k], at);
        }
      }
    }

    // Robot future rows relative to the node (robot model).
    if (!c.robot_future_st.empty()) {
      if (robot < 0) return Status::InvalidArgument(golden.path + ": robot_future_st given but the scene has no robot");
      const int PHr = c.robot_future_st.shape[0] - 1, Dr = c.robot_future_st.shape[1];
      buf.assign(static_cast<size_t>((PHr + 1) * Dr), 0.f);
      inputs.robot_future(a, tracks[static_cast<size_t>(robot)], agent, c.t, PHr, buf.data(), buf.data() + Dr);
      for (size_t k = 0; k < buf.size(); ++k) fields.compare("robot_future_st", buf[k], c.robot_future_st.data[k], at);
    }
    // The cropped map patch (before *2-1) against the original's.
    if (c.map_patch_index >= 0 && golden.has_map && am.map_encoder && golden.map_patches.shape.size() == 4) {
      const size_t per =
          static_cast<size_t>(golden.map_patches.shape[1] * golden.map_patches.shape[2] * golden.map_patches.shape[3]);
      buf.assign(per, 0.f);
      inputs.map_input(golden.map, a, agent, c.t, buf.data());
      const size_t off = static_cast<size_t>(c.map_patch_index) * per;
      if (off + per <= golden.map_patches.data.size())
        for (size_t k = 0; k < per; ++k)
          fields.compare("map_patch", (buf[k] + 1.f) * 0.5f, golden.map_patches.data[off + k], at);
    }

    // Model outputs for this case's agent alone (the others at t do not change it).
    request.only_agents = &node;
    request.num_only_agents = 1;
    Status s = (*predictor)->predict(scene, c.t, request, pred);
    if (!s.ok()) return s.with_context(golden.path + " t=" + std::to_string(c.t));
    size_t slot = pred.num_agents();
    for (size_t k = 0; k < pred.num_agents(); ++k)
      if (pred.agent(k).scene_index == node) slot = k;
    if (slot == pred.num_agents()) {
      fields.count_mismatch("predicted", true, at);
      continue;
    }
    fields.count_mismatch("predicted", false, at);
    const int K = pred.num_modes(), PH = pred.horizon();  // K^N joint modes
    const size_t latent_values = static_cast<size_t>(pred.latent_n() * pred.latent_k());
    if (!c.pz.data.empty() && c.pz.data.size() != latent_values)
      return Status::InvalidArgument(golden.path + ": " + at + " pz has " + std::to_string(c.pz.data.size()) +
                                     " values; the model's p(z|x) is [N][K] = " + std::to_string(latent_values));
    if (!c.modes.data.empty() && c.modes.data.size() != static_cast<size_t>(K * PH * 2))
      return Status::InvalidArgument(golden.path + ": " + at + " modes has " + std::to_string(c.modes.data.size()) +
                                     " values; the model has K^N = " + std::to_string(K) + " modes of " +
                                     std::to_string(PH) + " steps");
    for (size_t k = 0; k < c.x_enc.data.size(); ++k)
      fields.compare("x_enc", pred.condition(slot)[k], c.x_enc.data[k], at);
    // p(z|x) per latent, [N][K] (the golden's pz is [K] for N = 1).
    for (size_t k = 0; k < c.pz.data.size(); ++k) fields.compare("pz", pred.latent_pz(slot)[k], c.pz.data[k], at);
    TRAJRT_RETURN_IF_ERROR(compare_trajectories(golden, c, am, pred, slot, at, fields));
    // The decoder's control-space Gaussians of the most-likely path (before the dynamics).
    const ControlGaussian* u = pred.most_likely_controls(slot);
    for (size_t k = 0; k < c.ml_control_mus.data.size() && k < static_cast<size_t>(PH * 2); ++k) {
      fields.compare("ml_control_mus", u[k / 2].mu[k % 2], c.ml_control_mus.data[k], at);
      if (k < c.ml_control_log_sigmas.data.size())
        fields.compare("ml_control_log_sigmas", u[k / 2].log_sigma[k % 2], c.ml_control_log_sigmas.data[k], at);
    }
    for (size_t k = 0; k < c.ml_control_corrs.data.size() && k < static_cast<size_t>(PH); ++k)
      fields.compare("ml_control_corrs", u[k].corr, c.ml_control_corrs.data[k], at);
    // The map CNN output is the condition's tail.
    if (!c.map_encoding.empty() && am.map_encoder) {
      const size_t X = static_cast<size_t>(
          am.encoder.values[static_cast<size_t>(am.encoder.find_output(ValueRole::Condition))].shape[0]);
      const size_t n = c.map_encoding.data.size();
      for (size_t k = 0; k < n && n <= X; ++k)
        fields.compare("map_encoding", pred.condition(slot)[X - n + k], c.map_encoding.data[k], at);
    }
  }
  CheckResult result;
  result.model = golden.model;
  result.golden = golden.path;
  result.kernel_path = (*predictor)->kernel_path();
  result.precision = precision_name((*predictor)->precision());
  result.precision_note = (*predictor)->precision_note();
  result.cases = golden.cases.size();
  result.fields = fields.take();
  return result;
}

}  // namespace trajrt::golden
