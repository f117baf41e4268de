// ETH/UCY evaluation as Trajectron++'s experiments/pedestrians/evaluate.py and
// trajectron/evaluation/evaluation.py compute it (../shared/docs/published.md):
//   * every node at every timestep with >= 7 history and >= 12 future steps;
//   * ML: all latent modes decoded with the GMM mean fed back, per future step the
//     grid-search mode (gmm_mode.h) of the action-space mixture weighted by p(z|x),
//     integrated to positions; also the argmax-z path (mlz);
//   * best-of-20: 20 samples, per prediction the minimum ADE and minimum FDE;
//   * KDE NLL: 2000 samples, per step a Scott's-rule KDE at the ground truth, log-pdf
//     clipped below at -20, averaged over steps, negated.
// Every metric is averaged over node-timesteps and reported with its standard error.
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "datasets.h"
#include "eth_ucy_reader.h"
#include "owned_scene.h"
#include "trajrt/predictor.h"

namespace trajrt::eval {

struct EvalOptions {
  bool ml = true, bo20 = true, kde = true;
  uint64_t seed = 0;
  int best_of = 20;
  int kde_samples = 2000;
  int min_history = 7;
  int min_future = 12;
  // Latent-mode pruning (PredictRequest::prune_*): applied to the ML mixture and, as
  // the caller asks for it here, to the sampled metrics' z draws too.
  double prune_mass = 0.0;
  int prune_topk = 0;
  Precision precision = Precision::fp32;  // PredictorOptions::precision
};

// Mean and standard error of one metric over node-timesteps.
struct MetricStats {
  double sum = 0, sum_sq = 0;
  size_t n = 0;
  void add(double v) {
    sum += v;
    sum_sq += v * v;
    ++n;
  }
  void merge(const MetricStats& o) {
    sum += o.sum;
    sum_sq += o.sum_sq;
    n += o.n;
  }
  double mean() const;
  double standard_error() const;  // sample std / sqrt(n)
};

struct EvalResult {
  std::string name;
  MetricStats ml_ade, ml_fde, mlz_ade, mlz_fde, bo20_ade, bo20_fde, kde_nll;
  size_t n = 0;  // node-timesteps evaluated
  // How many latent modes were kept per node-timestep (index = count), ML pass.
  std::vector<size_t> kept_modes_histogram = std::vector<size_t>(65, 0);
  // The data set's mismatches with the model (dataset_mismatches), for the caller to show.
  std::vector<std::string> warnings;
  // The decoder precision that ran (PredictorOptions::precision: fp32 where bf16 is not
  // available), and the predictor's note when it differs from the one asked for.
  Precision precision = Precision::fp32;
  std::string precision_note;
  void merge(const EvalResult& o);
};

// One node-timestep's metric values, the unit EvalResult's sums are built from. Metrics the
// options did not ask for are NaN (kept_modes -1).
struct NodeMetrics {
  size_t scene_index = 0;  // the agent's index in the scene
  double ml_ade = NAN, ml_fde = NAN, mlz_ade = NAN, mlz_fde = NAN;
  double bo20_ade = NAN, bo20_fde = NAN, kde_nll = NAN;
  int kept_modes = -1;  // latent modes kept (ML pass)
};

// Evaluates every eligible node at timestep t of one scene into `nodes` (cleared first; in
// the order evaluate_scene adds them). The sampled passes are seeded from (options.seed,
// scene_index, t) alone, so any subset of timesteps, evaluated anywhere in any order,
// reproduces the single-process values bit for bit.
Status evaluate_timestep(Predictor& predictor, Prediction& out, const data::OwnedScene& scene, size_t scene_index,
                         int t, const EvalOptions& options, std::vector<NodeMetrics>& nodes);

// Adds one node-timestep to `result` (the metrics the options ask for). Adding the nodes of
// every timestep in scene, timestep, node order gives exactly evaluate_scene's sums.
void accumulate(const NodeMetrics& node, const EvalOptions& options, EvalResult& result);

// Progress: (timesteps done, timesteps in all scenes of this call).
using Progress = std::function<void(size_t, size_t)>;

// Evaluates one scene (predictor built for it: max_agents >= its agents, max_samples >=
// kde_samples). Stops early, returning Ok with what it has, when *stop becomes true.
Status evaluate_scene(Predictor& predictor, Prediction& out, const data::OwnedScene& scene, size_t scene_index,
                      const EvalOptions& options, EvalResult& result, const Progress& progress,
                      const std::atomic<bool>* stop, size_t progress_offset, size_t progress_total);

// The scenes' distinct mismatches with the model (data::scene_model_mismatches): legal,
// evaluated anyway, but worth a warning (another dt, other standardization statistics).
std::vector<std::string> dataset_mismatches(const Model& model, const std::vector<data::OwnedScene>& scenes);

// Evaluates one ETH/UCY data set (datasets.h): its scenes read by read_scenes (raw files
// with `derivative` at the model's dt, or a pickle's scenes as stored), all evaluated by
// one predictor sized for the largest one; `result` gets the data set's name and every
// scene's node-timesteps, and `result.warnings` its dataset_mismatches. Progress counts timesteps over all its scenes.
// An unreadable file is an error naming it.
Status evaluate_dataset(const std::shared_ptr<const Model>& model, const Dataset& dataset, data::Derivative derivative,
                        const EvalOptions& options, EvalResult& result, const Progress& progress,
                        const std::atomic<bool>* stop);

}  // namespace trajrt::eval
