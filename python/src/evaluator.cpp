#include "evaluator.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <memory>
#include <mutex>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "datasets.h"
#include "errors.h"
#include "eth_ucy_reader.h"
#include "eval_json.h"
#include "evaluation.h"
#include "trajectron_pickle_reader.h"

namespace py = pybind11;

namespace trajrt::python {
namespace {

// Columns of a record row: where it comes from, then NodeMetrics.
enum Column { kScene, kT, kAgent, kMlAde, kMlFde, kMlzAde, kMlzFde, kBo20Ade, kBo20Fde, kKdeNll, kKept, kColumns };

using Timestep = std::pair<size_t, int>;  // (scene index, t)

eval::EvalOptions eval_options(const std::vector<std::string>& metrics, uint64_t seed, double prune_mass,
                               int prune_topk) {
  eval::EvalOptions o;
  o.ml = o.bo20 = o.kde = false;
  for (const std::string& m : metrics) {
    if (m == "ml")
      o.ml = true;
    else if (m == "bo20")
      o.bo20 = true;
    else if (m == "kde")
      o.kde = true;
    else
      invalid("unknown metric '" + m + "' (ml, bo20, kde)");
  }
  o.seed = seed;
  o.prune_mass = prune_mass;
  o.prune_topk = prune_topk;
  return o;
}

class Evaluator {
 public:
  Evaluator(std::shared_ptr<const Model> model, const std::vector<std::string>& files, const std::string& derivative,
            const eval::EvalOptions& options)
      : model_(std::move(model)), options_(options) {
    data::Derivative d;
    if (!data::parse_derivative(derivative, d)) invalid("derivative must be 'central' or 'causal'");
    // The data set as `trajrt eval` reads it: one Trajectron++ pickle, or raw tracker files.
    eval::Dataset ds;
    ds.files = files;
    ds.pickle = files.size() == 1 && data::is_trajectron_pickle_path(files[0]);
    check(eval::read_scenes(ds, d, model_->environment.dt, data::pedestrian_state(*model_), scenes_));
    size_t max_agents = 1;
    for (const data::OwnedScene& s : scenes_) max_agents = std::max(max_agents, s.agents.size());
    // The predictor `trajrt eval` builds (its capacities change no value).
    PredictorOptions po;
    po.max_agents = max_agents;
    po.max_neighbors = max_agents;
    po.max_samples = options_.kde ? options_.kde_samples : options_.best_of;
    predictor_ = take(Predictor::create(model_, po));
    out_ = predictor_->make_prediction();
  }

  std::vector<Timestep> timesteps() const {
    std::vector<Timestep> out;
    for (size_t s = 0; s < scenes_.size(); ++s)
      for (int t = 0; t < scenes_[s].timesteps; ++t) out.emplace_back(s, t);
    return out;
  }

  py::array_t<double> evaluate(const std::vector<Timestep>& timesteps) {
    std::vector<double> rows;
    Status s;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);  // one call at a time (one predictor)
      s = evaluate_into(timesteps, rows);
    }
    check(std::move(s));
    py::array_t<double> out({static_cast<py::ssize_t>(rows.size() / kColumns), static_cast<py::ssize_t>(kColumns)});
    std::copy(rows.begin(), rows.end(), out.mutable_data());
    return out;
  }

 private:
  Status evaluate_into(const std::vector<Timestep>& timesteps, std::vector<double>& rows) {
    std::vector<eval::NodeMetrics> nodes;
    for (const auto& [scene, t] : timesteps) {
      if (scene >= scenes_.size())
        return Status::InvalidArgument("scene index " + std::to_string(scene) + " out of range");
      TRAJRT_RETURN_IF_ERROR(eval::evaluate_timestep(*predictor_, out_, scenes_[scene], scene, t, options_, nodes));
      for (const eval::NodeMetrics& n : nodes)
        rows.insert(rows.end(), {static_cast<double>(scene), static_cast<double>(t), static_cast<double>(n.scene_index),
                                 n.ml_ade, n.ml_fde, n.mlz_ade, n.mlz_fde, n.bo20_ade, n.bo20_fde, n.kde_nll,
                                 static_cast<double>(n.kept_modes)});
    }
    return Status::Ok();
  }

  std::shared_ptr<const Model> model_;
  eval::EvalOptions options_;
  std::vector<data::OwnedScene> scenes_;
  std::unique_ptr<Predictor> predictor_;
  Prediction out_;
  std::mutex mutex_;
};

// Records (rows of any shards, any order of timesteps) -> `trajrt eval --json`'s object as text.
std::string reduce(const std::vector<py::array_t<double, py::array::c_style | py::array::forcecast>>& shards,
                   const eval::EvalOptions& options) {
  std::vector<const double*> rows;
  for (const auto& shard : shards) {
    if (shard.ndim() != 2 || shard.shape(1) != kColumns)
      invalid("records must be [n, " + std::to_string(kColumns) + "]");
    for (py::ssize_t r = 0; r < shard.shape(0); ++r) rows.push_back(shard.data(r, 0));
  }
  // Stable: within one timestep the rows keep the order evaluate_timestep gave them.
  std::stable_sort(rows.begin(), rows.end(), [](const double* a, const double* b) {
    return a[kScene] != b[kScene] ? a[kScene] < b[kScene] : a[kT] < b[kT];
  });
  eval::EvalResult result;
  for (const double* r : rows) {
    eval::NodeMetrics n;
    n.scene_index = static_cast<size_t>(r[kAgent]);
    n.ml_ade = r[kMlAde], n.ml_fde = r[kMlFde], n.mlz_ade = r[kMlzAde], n.mlz_fde = r[kMlzFde];
    n.bo20_ade = r[kBo20Ade], n.bo20_fde = r[kBo20Fde], n.kde_nll = r[kKdeNll];
    n.kept_modes = static_cast<int>(r[kKept]);
    eval::accumulate(n, options, result);
  }
  return eval::to_json(result, eval::columns_of(options)).dump();
}

}  // namespace

void bind_evaluator(py::module_& m) {
  py::class_<Evaluator>(m, "Evaluator")
      .def(py::init([](std::shared_ptr<Model> model, const std::vector<std::string>& files,
                       const std::string& derivative, const std::vector<std::string>& metrics, uint64_t seed,
                       double prune_mass, int prune_topk) {
             return std::make_unique<Evaluator>(std::move(model), files, derivative,
                                                eval_options(metrics, seed, prune_mass, prune_topk));
           }),
           py::arg("model"), py::arg("files"), py::arg("derivative"), py::arg("metrics"), py::arg("seed") = 0,
           py::arg("prune_mass") = 0.0, py::arg("prune_topk") = 0)
      .def("timesteps", &Evaluator::timesteps)
      .def("evaluate", &Evaluator::evaluate, py::arg("timesteps"));
  m.def(
      "reduce_records",
      [](const std::vector<py::array_t<double, py::array::c_style | py::array::forcecast>>& shards,
         const std::vector<std::string>& metrics, uint64_t seed, double prune_mass,
         int prune_topk) { return reduce(shards, eval_options(metrics, seed, prune_mass, prune_topk)); },
      py::arg("shards"), py::arg("metrics"), py::arg("seed") = 0, py::arg("prune_mass") = 0.0,
      py::arg("prune_topk") = 0);
  m.def(
      "find_datasets",
      [](const std::string& path) {
        std::string error;
        std::vector<eval::Dataset> found = eval::find_datasets(path, error);
        if (found.empty()) throw StatusError{Status::NotFound(error)};
        std::vector<std::pair<std::string, std::vector<std::string>>> out;
        for (auto& d : found) out.emplace_back(d.name, d.files);
        return out;
      },
      py::arg("path"));
}

}  // namespace trajrt::python
