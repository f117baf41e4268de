#include "evaluation.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "gmm_mode.h"
#include "kde.h"
#include "scene_model_check.h"
#include "trajrt/scene_inputs.h"

namespace trajrt::eval {

double MetricStats::mean() const { return n ? sum / static_cast<double>(n) : std::nan(""); }

double MetricStats::standard_error() const {
  if (n < 2) return std::nan("");
  const double m = mean();
  const double var = std::max(0.0, (sum_sq - static_cast<double>(n) * m * m) / static_cast<double>(n - 1));
  return std::sqrt(var / static_cast<double>(n));
}

void EvalResult::merge(const EvalResult& o) {
  for (auto [a, b] : {std::pair{&ml_ade, &o.ml_ade},
                      {&ml_fde, &o.ml_fde},
                      {&mlz_ade, &o.mlz_ade},
                      {&mlz_fde, &o.mlz_fde},
                      {&bo20_ade, &o.bo20_ade},
                      {&bo20_fde, &o.bo20_fde},
                      {&kde_nll, &o.kde_nll}})
    a->merge(*b);
  n += o.n;
  for (size_t i = 0; i < kept_modes_histogram.size() && i < o.kept_modes_histogram.size(); ++i)
    kept_modes_histogram[i] += o.kept_modes_histogram[i];
}

namespace {

// Euclidean errors of a [PH][2] path against the ground truth [PH][2] (double).
void path_errors(const float* path, const double* gt, int ph, double& ade, double& fde) {
  double sum = 0, last = 0;
  for (int k = 0; k < ph; ++k) {
    last =
        std::hypot(static_cast<double>(path[2 * k]) - gt[2 * k], static_cast<double>(path[2 * k + 1]) - gt[2 * k + 1]);
    sum += last;
  }
  ade = sum / ph;
  fde = last;
}

uint64_t mix_seed(uint64_t seed, uint64_t scene, uint64_t t, uint64_t pass) {
  uint64_t z = seed ^ (scene * 0x9e3779b97f4a7c15ULL) ^ (t * 0xc2b2ae3d27d4eb4fULL) ^ (pass * 0x165667b19e3779f9ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

Status evaluate_timestep(Predictor& predictor, Prediction& out, const data::OwnedScene& scene, size_t scene_index,
                         int t, const EvalOptions& options, std::vector<NodeMetrics>& nodes) {
  nodes.clear();
  // The metrics compare positions; a Linear model's paths are velocities (dynamics.h).
  for (const AgentModel& am : predictor.model().graph().agents)
    if (am.dynamics.kind == DynamicsKind::Linear)
      return Status::Unsupported(am.node_type +
                                 " has Linear dynamics: its paths are velocities, and the "
                                 "evaluation's ADE/FDE/NLL are position metrics");
  // For N > 1 latents, the mixtures weight the K^N joint modes by prod_n p(z_n|x)
  // (Prediction::pz): the original's full_dist cannot run with N > 1.
  const Scene view = scene.scene();
  const int ph = predictor.model().hyperparameters.prediction_horizon;
  const float dt = predictor.model().environment.dt;
  std::vector<size_t> eligible;
  for (size_t i = 0; i < scene.agents.size(); ++i) {
    const data::OwnedAgent& a = scene.agents[i];
    if (!predictor.model().graph().find_agent(a.type)) continue;
    if (t - a.first_timestep >= options.min_history && a.last_timestep() - t >= options.min_future)
      eligible.push_back(i);
  }
  if (eligible.empty()) return Status::Ok();
  std::vector<double> gt(static_cast<size_t>(ph) * 2);
  std::vector<MixtureComponent2> mixture;
  std::vector<double> scratch;
  std::vector<float> ml_path(static_cast<size_t>(ph) * 2), velocities(static_cast<size_t>(ph) * 2);
  std::vector<float> step_points;
  PredictRequest request;
  request.prune_mass = options.prune_mass;
  request.prune_topk = options.prune_topk;
  request.prune_sampling = options.prune_mass > 0 || options.prune_topk > 0;
  request.only_agents = eligible.data();
  request.num_only_agents = eligible.size();

  auto ground_truth = [&](size_t scene_idx) {
    const AgentTrack& a = view.agents[scene_idx];
    for (int k = 0; k < ph; ++k) {
      const double* s = SceneInputs::state_at(a, t + 1 + k);
      gt[2 * static_cast<size_t>(k)] = s[0];
      gt[2 * static_cast<size_t>(k) + 1] = s[1];
    }
  };
  // Every pass predicts the same agents in the same order: the node record of pass row a.
  auto node = [&](size_t a) -> NodeMetrics& {
    if (nodes.size() <= a) nodes.resize(a + 1);
    nodes[a].scene_index = out.agent(a).scene_index;
    return nodes[a];
  };

  if (options.ml) {
    request.most_likely = true;
    request.all_modes = true;
    request.num_samples = 0;
    TRAJRT_RETURN_IF_ERROR(predictor.predict(view, t, request, out));
    const int K = out.num_modes();
    for (size_t a = 0; a < out.num_agents(); ++a) {
      ground_truth(out.agent(a).scene_index);
      NodeMetrics& rec = node(a);
      rec.kept_modes = out.num_kept_modes(a);
      // Per step, the mode of the p(z|x)-weighted action mixture (kept modes), then integrated.
      for (int k = 0; k < ph; ++k) {
        mixture.clear();
        for (int z = 0; z < K; ++z) {
          if (!out.mode_kept(a, z)) continue;
          const ControlGaussian& g = out.mode_controls(a, z)[k];
          mixture.push_back({std::log(static_cast<double>(out.pz(a)[z])),
                             {g.mu[0], g.mu[1]},
                             {g.log_sigma[0], g.log_sigma[1]},
                             g.corr});
        }
        double mode[2];
        if (!gmm_grid_mode(mixture.data(), mixture.size(), mode, &scratch)) {
          // Degenerate grid (all means equal on an axis): the original would fail; use the mean.
          mode[0] = mixture[0].mu[0];
          mode[1] = mixture[0].mu[1];
        }
        velocities[2 * static_cast<size_t>(k)] = static_cast<float>(mode[0]);
        velocities[2 * static_cast<size_t>(k) + 1] = static_cast<float>(mode[1]);
      }
      const double* cur = SceneInputs::state_at(view.agents[out.agent(a).scene_index], t);
      const float p0[2] = {static_cast<float>(cur[0]), static_cast<float>(cur[1])};
      float acc[2] = {0.f, 0.f};
      for (int k = 0; k < ph; ++k)
        for (int d = 0; d < 2; ++d) {
          acc[d] += velocities[2 * static_cast<size_t>(k) + static_cast<size_t>(d)];
          ml_path[2 * static_cast<size_t>(k) + static_cast<size_t>(d)] = acc[d] * dt + p0[d];
        }
      path_errors(ml_path.data(), gt.data(), ph, rec.ml_ade, rec.ml_fde);
      path_errors(out.most_likely(a), gt.data(), ph, rec.mlz_ade, rec.mlz_fde);
    }
  }
  // A sampled pass: n samples seeded from (seed, scene, t, pass) alone.
  auto predict_samples = [&](int n, uint64_t pass) {
    request.most_likely = false;
    request.all_modes = false;
    request.num_samples = n;
    request.seed = mix_seed(options.seed, scene_index, static_cast<uint64_t>(t), pass);
    return predictor.predict(view, t, request, out);
  };
  if (options.bo20) {
    TRAJRT_RETURN_IF_ERROR(predict_samples(options.best_of, 1));
    for (size_t a = 0; a < out.num_agents(); ++a) {
      ground_truth(out.agent(a).scene_index);
      double best_ade = INFINITY, best_fde = INFINITY;
      for (int s = 0; s < out.num_samples(); ++s) {
        double ade, fde;
        path_errors(out.sample(a, s), gt.data(), ph, ade, fde);
        best_ade = std::min(best_ade, ade);
        best_fde = std::min(best_fde, fde);
      }
      node(a).bo20_ade = best_ade;
      node(a).bo20_fde = best_fde;
    }
  }
  if (options.kde) {
    TRAJRT_RETURN_IF_ERROR(predict_samples(options.kde_samples, 2));
    step_points.resize(static_cast<size_t>(out.num_samples()) * 2);
    for (size_t a = 0; a < out.num_agents(); ++a) {
      ground_truth(out.agent(a).scene_index);
      double ll = 0;
      for (int k = 0; k < ph; ++k) {
        for (int s = 0; s < out.num_samples(); ++s) {
          step_points[2 * static_cast<size_t>(s)] = out.sample(a, s)[2 * k];
          step_points[2 * static_cast<size_t>(s) + 1] = out.sample(a, s)[2 * k + 1];
        }
        double lp = kde_log_pdf(step_points.data(), static_cast<size_t>(out.num_samples()),
                                gt[2 * static_cast<size_t>(k)], gt[2 * static_cast<size_t>(k) + 1]);
        ll += std::max(lp, -20.0) / ph;  // NaN (singular) propagates, as the original's nan
      }
      node(a).kde_nll = -ll;
    }
  }
  return Status::Ok();
}

void accumulate(const NodeMetrics& node, const EvalOptions& options, EvalResult& result) {
  if (options.ml) {
    if (node.kept_modes >= 0 && static_cast<size_t>(node.kept_modes) < result.kept_modes_histogram.size())
      ++result.kept_modes_histogram[static_cast<size_t>(node.kept_modes)];
    result.ml_ade.add(node.ml_ade);
    result.ml_fde.add(node.ml_fde);
    result.mlz_ade.add(node.mlz_ade);
    result.mlz_fde.add(node.mlz_fde);
  }
  if (options.bo20) {
    result.bo20_ade.add(node.bo20_ade);
    result.bo20_fde.add(node.bo20_fde);
  }
  if (options.kde) result.kde_nll.add(node.kde_nll);
  if (options.ml || options.bo20 || options.kde) ++result.n;
}

Status evaluate_scene(Predictor& predictor, Prediction& out, const data::OwnedScene& scene, size_t scene_index,
                      const EvalOptions& options, EvalResult& result, const Progress& progress,
                      const std::atomic<bool>* stop, size_t progress_offset, size_t progress_total) {
  std::vector<NodeMetrics> nodes;
  for (int t = 0; t < scene.timesteps; ++t) {
    if (stop && stop->load()) break;
    if (progress) progress(progress_offset + static_cast<size_t>(t), progress_total);
    TRAJRT_RETURN_IF_ERROR(evaluate_timestep(predictor, out, scene, scene_index, t, options, nodes));
    for (const NodeMetrics& node : nodes) accumulate(node, options, result);
  }
  return Status::Ok();
}

std::vector<std::string> dataset_mismatches(const Model& model, const std::vector<data::OwnedScene>& scenes) {
  std::vector<std::string> warnings;
  for (const data::OwnedScene& scene : scenes)
    for (std::string& w : data::scene_model_mismatches(model, scene))
      if (std::find(warnings.begin(), warnings.end(), w) == warnings.end()) warnings.push_back(std::move(w));
  return warnings;
}

Status evaluate_dataset(const std::shared_ptr<const Model>& model, const Dataset& dataset, data::Derivative derivative,
                        const EvalOptions& options, EvalResult& result, const Progress& progress,
                        const std::atomic<bool>* stop) {
  std::vector<data::OwnedScene> scenes;
  TRAJRT_RETURN_IF_ERROR(
      read_scenes(dataset, derivative, model->environment.dt, data::pedestrian_state(*model), scenes));
  size_t total_steps = 0, max_agents = 1;
  for (const data::OwnedScene& scene : scenes) {
    total_steps += static_cast<size_t>(scene.timesteps);
    max_agents = std::max(max_agents, scene.agents.size());
  }
  PredictorOptions po;
  po.max_agents = max_agents;
  po.max_neighbors = max_agents;
  po.max_samples = options.kde ? options.kde_samples : options.bo20 ? options.best_of : 0;
  po.precision = options.precision;
  auto predictor = Predictor::create(model, po);
  if (!predictor.ok()) return predictor.status();
  Prediction out = (*predictor)->make_prediction();
  result.name = dataset.name;
  result.warnings = dataset_mismatches(*model, scenes);
  result.precision = (*predictor)->precision();
  result.precision_note = (*predictor)->precision_note();
  size_t offset = 0;
  for (size_t si = 0; si < scenes.size(); ++si) {
    if (Status s =
            evaluate_scene(**predictor, out, scenes[si], si, options, result, progress, stop, offset, total_steps);
        !s.ok())
      return s;
    offset += static_cast<size_t>(scenes[si].timesteps);
  }
  return Status::Ok();
}

}  // namespace trajrt::eval
