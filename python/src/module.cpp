// trajrt._core: the C++ API (runtime/include/trajrt/*.h) for Python. The Python
// package (python/trajrt) wraps these classes with keyword arguments and docstrings;
// see docs/python.md. The GIL is released while predict() and step() run: every
// input is first copied into C++-owned memory (OwnedScene, OwnedFrame).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "errors.h"
#include "eth_ucy_reader.h"
#include "evaluator.h"
#include "json_scene_reader.h"
#include "outputs.h"
#include "scene_convert.h"
#include "scene_model_check.h"
#include "trajectron_pickle_reader.h"
#include "trajrt/online_predictor.h"
#include "trajrt/predictor.h"

namespace py = pybind11;

namespace trajrt::python {
namespace {

using ModelPtr = std::shared_ptr<const Model>;
// pybind11 holders cannot be shared_ptr<const T>: Python holds shared_ptr<Model>, and
// binds only const members.
using PyModelPtr = std::shared_ptr<Model>;

// A Scene with the memory it views (shared so that Python can hold it).
struct PyScene {
  data::OwnedScene owned;
};

// The PredictRequest fields, as keyword arguments (the defaults are PredictRequest's).
struct RequestArgs {
  PredictRequest request;
  std::vector<size_t> only_agents;
};

RequestArgs make_request(bool most_likely, bool all_modes, bool most_likely_distribution, bool full_distribution,
                         int num_samples, uint64_t seed, bool keep_condition, double prune_mass, int prune_topk,
                         bool prune_sampling, const std::optional<std::vector<size_t>>& only_agents,
                         int64_t deadline_us) {
  RequestArgs r;
  r.request.most_likely = most_likely;
  r.request.all_modes = all_modes;
  r.request.most_likely_distribution = most_likely_distribution;
  r.request.full_distribution = full_distribution;
  r.request.num_samples = num_samples;
  r.request.seed = seed;
  r.request.keep_condition = keep_condition;
  r.request.prune_mass = prune_mass;
  r.request.prune_topk = prune_topk;
  r.request.prune_sampling = prune_sampling;
  r.request.deadline_us = deadline_us;
  if (only_agents) {
    r.only_agents = *only_agents;
    r.request.only_agents = r.only_agents.data();
    r.request.num_only_agents = r.only_agents.size();
  }
  return r;
}

#define TRAJRT_REQUEST_ARGS                                                                                 \
  py::arg("most_likely") = true, py::arg("all_modes") = false, py::arg("most_likely_distribution") = false, \
  py::arg("full_distribution") = false, py::arg("num_samples") = 0, py::arg("seed") = 0,                    \
  py::arg("keep_condition") = false, py::arg("prune_mass") = 0.0, py::arg("prune_topk") = 0,                \
  py::arg("prune_sampling") = false, py::arg("only_agents") = py::none(), py::arg("deadline_us") = 0

// The fields PredictorOptions and OnlineOptions share; kernel_path points into the caller's string.
template <typename Options>
void set_common_options(Options& o, size_t max_agents, size_t max_neighbors, int max_samples, int threads,
                        size_t decoder_tile_rows, const std::optional<std::string>& kernel_path) {
  o.max_agents = max_agents;
  o.max_neighbors = max_neighbors;
  o.max_samples = max_samples;
  o.threads = threads;
  o.decoder_tile_rows = decoder_tile_rows;
  o.kernel_path = kernel_path ? kernel_path->c_str() : nullptr;
}

// The `precision=` keyword ("fp32" or "bf16").
Precision precision_arg(const std::string& precision) {
  Precision p = Precision::fp32;
  if (!parse_precision(precision, &p)) invalid("precision must be 'fp32' or 'bf16', got '" + precision + "'");
  return p;
}

class PyPredictor {
 public:
  PyPredictor(PyModelPtr model, size_t max_agents, size_t max_neighbors, int max_samples, int threads,
              size_t decoder_tile_rows, std::optional<std::string> kernel_path, const std::string& precision)
      : model_(std::move(model)), kernel_path_(std::move(kernel_path)) {
    PredictorOptions o;
    set_common_options(o, max_agents, max_neighbors, max_samples, threads, decoder_tile_rows, kernel_path_);
    o.precision = precision_arg(precision);
    predictor_ = take(Predictor::create(model_, o));
    out_ = predictor_->make_prediction();
  }

  py::dict predict(const PyScene& scene, int t, const RequestArgs& args) {
    const Scene view = scene.owned.scene();
    Status s;
    // One call at a time (the predictor owns its arena and out_), taken without the GIL;
    // held until out_ is copied.
    std::unique_lock<std::mutex> lock(mutex_, std::defer_lock);
    {
      py::gil_scoped_release release;
      lock.lock();
      s = predictor_->predict(view, t, args.request, out_);
    }
    check(std::move(s));
    std::vector<std::string> ids;
    for (size_t a = 0; a < out_.num_agents(); ++a) ids.emplace_back(view.agents[out_.agent(a).scene_index].id);
    return prediction_to_dict(*model_, out_, args.request, ids);
  }

  const Predictor& predictor() const { return *predictor_; }

 private:
  ModelPtr model_;
  std::optional<std::string> kernel_path_;  // PredictorOptions::kernel_path points into it
  std::unique_ptr<Predictor> predictor_;
  Prediction out_;
  std::mutex mutex_;
};

class PyOnlinePredictor {
 public:
  PyOnlinePredictor(PyModelPtr model, const std::string& encoder, size_t max_agents, size_t max_neighbors,
                    int max_samples, size_t decoder_tile_rows, int threads, size_t max_id_length,
                    std::optional<std::string> kernel_path, const std::string& precision)
      : model_(std::move(model)), kernel_path_(std::move(kernel_path)) {
    OnlineOptions o;
    o.precision = precision_arg(precision);
    if (!parse_online_encoder(encoder, o.encoder))
      invalid("encoder must be 'window' or 'incremental', not '" + encoder + "'");
    set_common_options(o, max_agents, max_neighbors, max_samples, threads, decoder_tile_rows, kernel_path_);
    o.max_id_length = max_id_length;
    online_ = take(OnlinePredictor::create(model_, o));
    out_ = online_->make_prediction();
  }

  void step(int t, const py::sequence& agents) {
    OwnedFrame frame = frame_from_agents(agents);
    Status s;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      s = online_->step(t, frame.frame());
    }
    check(std::move(s));
  }

  py::dict predict(const RequestArgs& args) {
    Status s;
    std::unique_lock<std::mutex> lock(mutex_, std::defer_lock);  // as PyPredictor::predict
    {
      py::gil_scoped_release release;
      lock.lock();
      s = online_->predict(args.request, out_);
    }
    check(std::move(s));
    std::vector<std::string> ids;
    for (size_t a = 0; a < out_.num_agents(); ++a) ids.emplace_back(online_->agent_id(out_.agent(a).scene_index));
    return prediction_to_dict(*model_, out_, args.request, ids);
  }

  void reset() {
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    online_->reset();
  }

  OnlinePredictor& online() { return *online_; }

 private:
  ModelPtr model_;
  std::optional<std::string> kernel_path_;
  std::unique_ptr<OnlinePredictor> online_;
  Prediction out_;
  std::mutex mutex_;  // one call at a time, as PyPredictor
};

void bind_model(py::module_& m) {
  py::class_<Model, PyModelPtr>(m, "Model")
      .def_static(
          "load", [](const std::string& path) { return std::const_pointer_cast<Model>(take(Model::load(path))); },
          py::arg("path"))
      .def_property_readonly("dt", [](const Model& m) { return m.environment.dt; })
      .def_property_readonly("prediction_horizon", [](const Model& m) { return m.hyperparameters.prediction_horizon; })
      .def_property_readonly("minimum_history_length",
                             [](const Model& m) { return m.hyperparameters.minimum_history_length; })
      .def_property_readonly("maximum_history_length",
                             [](const Model& m) { return m.hyperparameters.maximum_history_length; })
      .def_property_readonly("latent_n", [](const Model& m) { return m.hyperparameters.latent_n; })
      .def_property_readonly("latent_k", [](const Model& m) { return m.hyperparameters.latent_k; })
      .def_property_readonly("environment", [](const Model& m) { return m.environment.name; })
      .def_property_readonly("robot_type", [](const Model& m) { return m.environment.robot_type; })
      .def_property_readonly("agent_types",
                             [](const Model& m) {
                               std::vector<std::string> out;
                               for (const AgentModel& a : m.graph().agents) out.push_back(a.node_type);
                               return out;
                             })
      .def_property_readonly("node_types",
                             [](const Model& m) {
                               std::vector<std::string> out;
                               for (const NodeTypeDef& n : m.environment.node_types) out.push_back(n.name);
                               return out;
                             })
      .def(
          "state_dim",
          [](const Model& m, const std::string& type) {
            const NodeTypeDef* n = m.find_node_type(type);
            if (!n) throw StatusError{Status::NotFound("node type '" + type + "' is not in the model's environment")};
            return n->state.size();
          },
          py::arg("node_type"));
}

void bind_scene(py::module_& m) {
  py::class_<PyScene, std::shared_ptr<PyScene>>(m, "Scene")
      .def_static(
          "from_json",
          [](const std::string& text, const std::string& base_dir, const std::string& source) {
            return std::make_shared<PyScene>(PyScene{take(data::parse_json_scene(text, base_dir, source))});
          },
          py::arg("text"), py::arg("base_dir") = ".", py::arg("source") = "<dict>")
      .def_static(
          "read_json",
          [](const std::string& path) { return std::make_shared<PyScene>(PyScene{take(data::read_json_scene(path))}); },
          py::arg("path"))
      .def_static(
          "read_eth_ucy",
          [](const std::string& path, const std::string& derivative, double dt, const PyModelPtr& model) {
            data::Derivative d;
            if (!data::parse_derivative(derivative, d)) invalid("derivative must be 'central' or 'causal'");
            // The model's PEDESTRIAN state layout (the released one without a model).
            const auto& layout = model ? data::pedestrian_state(*model) : data::released_pedestrian_state();
            return std::make_shared<PyScene>(PyScene{take(data::read_eth_ucy(path, d, dt, layout))});
          },
          py::arg("path"), py::arg("derivative") = "central", py::arg("dt") = 0.4, py::arg("model") = py::none())
      .def_static(
          "read_trajectron_pickle",
          [](const std::string& path) {
            std::vector<std::shared_ptr<PyScene>> out;
            for (data::OwnedScene& s : take(data::read_trajectron_pickle(path)))
              out.push_back(std::make_shared<PyScene>(PyScene{std::move(s)}));
            return out;
          },
          py::arg("path"),
          "Every scene of a Trajectron++ processed environment (.pkl), read by the restricted "
          "pickle reader (trajrt.trajectron.load_environment wraps it).")
      .def_static(
          "from_agents",
          [](const py::sequence& agents, double dt, const py::object& map) {
            return std::make_shared<PyScene>(PyScene{scene_from_agents(agents, dt, map)});
          },
          py::arg("agents"), py::arg("dt"), py::arg("map") = py::none())
      .def_property_readonly("name", [](const PyScene& s) { return s.owned.name; })
      .def_property_readonly("dt", [](const PyScene& s) { return s.owned.dt; })
      .def_property_readonly("timesteps", [](const PyScene& s) { return s.owned.timesteps; })
      .def_property_readonly("agent_ids",
                             [](const PyScene& s) {
                               std::vector<std::string> out;
                               for (const data::OwnedAgent& a : s.owned.agents) out.push_back(a.id);
                               return out;
                             })
      .def(
          "mismatches",
          [](const PyScene& s, const PyModelPtr& model) { return data::scene_model_mismatches(*model, s.owned); },
          py::arg("model"))
      .def("__len__", [](const PyScene& s) { return s.owned.agents.size(); })
      .def("to_json", [](const PyScene& s) { return data::scene_to_json(s.owned); });
}

void bind_predictors(py::module_& m) {
  py::class_<PyPredictor>(m, "Predictor")
      .def(py::init<PyModelPtr, size_t, size_t, int, int, size_t, std::optional<std::string>, const std::string&>(),
           py::arg("model"), py::arg("max_agents") = 256, py::arg("max_neighbors") = 64, py::arg("max_samples") = 2000,
           py::arg("threads") = 1, py::arg("decoder_tile_rows") = 64, py::arg("kernel_path") = py::none(),
           py::arg("precision") = "fp32")
      .def(
          "predict",
          [](PyPredictor& p, const PyScene& scene, int t, bool ml, bool modes, bool mld, bool full, int ns,
             uint64_t seed, bool cond, double pm, int pk, bool ps, const std::optional<std::vector<size_t>>& only,
             int64_t deadline) {
            return p.predict(scene, t, make_request(ml, modes, mld, full, ns, seed, cond, pm, pk, ps, only, deadline));
          },
          py::arg("scene"), py::arg("t"), TRAJRT_REQUEST_ARGS)
      .def_property_readonly("kernel_path",
                             [](const PyPredictor& p) { return std::string(p.predictor().kernel_path()); })
      .def_property_readonly(
          "precision", [](const PyPredictor& p) { return std::string(precision_name(p.predictor().precision())); })
      .def_property_readonly("precision_note", [](const PyPredictor& p) { return p.predictor().precision_note(); })
      .def_property_readonly("arena_bytes", [](const PyPredictor& p) { return p.predictor().arena_bytes(); });

  py::class_<PyOnlinePredictor>(m, "OnlinePredictor")
      .def(py::init<PyModelPtr, const std::string&, size_t, size_t, int, size_t, int, size_t,
                    std::optional<std::string>, const std::string&>(),
           py::arg("model"), py::arg("encoder") = "window", py::arg("max_agents") = 256, py::arg("max_neighbors") = 64,
           py::arg("max_samples") = 100, py::arg("decoder_tile_rows") = 64, py::arg("threads") = 1,
           py::arg("max_id_length") = 64, py::arg("kernel_path") = py::none(), py::arg("precision") = "fp32")
      .def("step", &PyOnlinePredictor::step, py::arg("t"), py::arg("frame"))
      .def(
          "predict",
          [](PyOnlinePredictor& p, bool ml, bool modes, bool mld, bool full, int ns, uint64_t seed, bool cond,
             double pm, int pk, bool ps, const std::optional<std::vector<size_t>>& only, int64_t deadline) {
            return p.predict(make_request(ml, modes, mld, full, ns, seed, cond, pm, pk, ps, only, deadline));
          },
          TRAJRT_REQUEST_ARGS)
      .def("reset", &PyOnlinePredictor::reset)
      .def_property_readonly("num_tracked", [](PyOnlinePredictor& p) { return p.online().num_tracked(); })
      .def_property_readonly("last_t", [](PyOnlinePredictor& p) { return p.online().last_t(); })
      .def_property_readonly("precision",
                             [](PyOnlinePredictor& p) { return std::string(precision_name(p.online().precision())); })
      .def_property_readonly("precision_note", [](PyOnlinePredictor& p) { return p.online().precision_note(); });
}

}  // namespace
}  // namespace trajrt::python

PYBIND11_MODULE(_core, m) {
  m.doc() = "trajrt's C++ runtime (use the trajrt package, not this module)";
  trajrt::python::register_errors(m);
  trajrt::python::bind_model(m);
  trajrt::python::bind_scene(m);
  trajrt::python::bind_predictors(m);
  trajrt::python::bind_evaluator(m);
}
