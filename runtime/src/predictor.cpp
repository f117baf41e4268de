#include "trajrt/predictor.h"

#include <algorithm>
#include <cmath>
#include <new>
#include <string>

#include "agent_runtime.h"
#include "decoder_rollout.h"
#include "exception_status.h"
#include "precision_choice.h"
#include "prediction_access.h"
#include "prediction_writer.h"
#include "predictor_core.h"
#include "trajrt/dcheck.h"
#include "trajrt/scene_inputs.h"

namespace trajrt {

using detail::AgentRuntime;
using detail::kMaxEdgeTypes;
using detail::value_floats;

// ------------------------------------------------------------------ Prediction

Prediction::Prediction(size_t max_agents, int latent_k, int horizon, int max_samples, int max_condition)
    : Prediction(max_agents, 1, latent_k, horizon, max_samples, max_condition) {}

Prediction::Prediction(size_t max_agents, int latent_n, int latent_k, int horizon, int max_samples, int max_condition)
    : latent_n_(latent_n),
      latent_k_(latent_k),
      num_modes_(static_cast<int>(std::max<int64_t>(0, joint_latent_modes(latent_n, latent_k)))),
      horizon_(horizon),
      max_samples_(max_samples),
      max_condition_(max_condition) {
  const size_t K = static_cast<size_t>(num_modes_), PH = static_cast<size_t>(horizon);
  agents_.resize(max_agents);
  pz_.resize(max_agents * K);
  pz_full_.resize(max_agents * K);
  latent_pz_.resize(max_agents * static_cast<size_t>(std::max(0, latent_n * latent_k)));
  kept_.resize(max_agents * K);
  num_kept_.resize(max_agents);
  dropped_mass_.resize(max_agents);
  covered_mass_.resize(max_agents);
  ml_.resize(max_agents * PH * 2);
  modes_.resize(max_agents * K * PH * 2);
  samples_.resize(max_agents * static_cast<size_t>(max_samples) * PH * 2);
  condition_.resize(max_agents * static_cast<size_t>(max_condition));
  ml_dist_.resize(max_agents * PH);
  ml_controls_.resize(max_agents * PH);
  mode_controls_.resize(max_agents * K * PH);
  full_dist_.resize(max_agents * PH * K);
  dist_in_position_.resize(max_agents);
}

// ------------------------------------------------------------------ Impl

namespace {

Status check_options(const PredictorOptions& options) {
  if (options.max_agents == 0) return Status::InvalidArgument("max_agents must be at least 1");
  if (options.max_samples < 0) return Status::InvalidArgument("max_samples must not be negative");
  if (options.decoder_tile_rows == 0) return Status::InvalidArgument("decoder_tile_rows must be at least 1");
  return Status::Ok();
}

// The robot's state size for a type whose encoder reads the robot future. The loader
// guarantees the rest (validate_model.cpp, validate_roles.cpp): the robot inputs come
// together, the environment names a robot type, and the robot and map inputs, the
// decoder's robot rows and the history rows have the sizes the environment fixes.
void bind_scene_inputs(const Model& model, const SceneInputs& inputs, AgentRuntime& ar) {
  if (ar.in_robot_future >= 0) {
    const NodeTypeDef* robot_type = model.find_node_type(model.environment.robot_type);
    TRAJRT_DCHECK(robot_type);
    ar.Dr = static_cast<int>(robot_type->state.size());
  }
  TRAJRT_DCHECK((ar.in_robot_present >= 0) == (ar.in_robot_future >= 0));
  TRAJRT_DCHECK(ar.in_robot_future < 0 || (ar.encoder.size(ar.in_robot_present) == static_cast<size_t>(ar.Dr) &&
                                           ar.encoder.size(ar.in_robot_future) ==
                                               static_cast<size_t>(ar.Dr * model.hyperparameters.prediction_horizon)));
  TRAJRT_DCHECK(ar.ds_robot < 0 || (ar.in_robot_future >= 0 &&
                                    value_floats(ar.def->decoder_step, ar.ds_robot) == static_cast<size_t>(ar.Dr)));
  TRAJRT_DCHECK(ar.in_map < 0 || ar.def->map_encoder);
  TRAJRT_DCHECK(ar.T == inputs.history_steps());
}

// The robot's track covers [t, t + PH] when the model conditions `ar`'s type on its future.
Status check_robot_future(const Scene& scene, int t, int PH, int robot, const AgentRuntime& ar) {
  if (!ar.needs_robot()) return Status::Ok();
  if (robot < 0)
    return Status::InvalidArgument("the model conditions " + ar.def->node_type +
                                   " predictions on the robot's future, but the scene has no robot agent "
                                   "(AgentTrack::is_robot)");
  const AgentTrack& r = scene.agents[robot];
  if (!SceneInputs::present(r, t) || !SceneInputs::present(r, t + PH))
    return Status::InvalidArgument("robot future missing: the model needs robot '" + std::string(r.id) +
                                   "' states from t = " + std::to_string(t) + " to t + " + std::to_string(PH) +
                                   ", its track covers " + std::to_string(r.first_timestep) + ".." +
                                   std::to_string(r.first_timestep + r.num_steps - 1));
  return Status::Ok();
}

// The scene has the map `ar`'s map encoder reads: its layers and a finite homography.
Status check_scene_map(const Scene& scene, const AgentRuntime& ar) {
  if (ar.in_map < 0) return Status::Ok();
  const MapEncoderDef& m = *ar.def->map_encoder;
  if (!scene.map)
    return Status::InvalidArgument("map missing: the model encodes a map for " + ar.def->node_type +
                                   " but the scene has none (Scene::map)");
  const SceneMap& map = *scene.map;
  bool finite = true;
  for (const auto& row : map.homography)
    for (double v : row) finite = finite && std::isfinite(v);
  if (!map.data || map.channels != m.map_channels || map.size_x <= 0 || map.size_y <= 0 || !finite)
    return Status::InvalidArgument("the scene map has " + std::to_string(map.channels) + " layers of " +
                                   std::to_string(map.size_x) + " x " + std::to_string(map.size_y) +
                                   (finite ? "" : " with a non-finite homography") +
                                   "; the model's map encoder needs " + std::to_string(m.map_channels) + " layers");
  return Status::Ok();
}

}  // namespace

struct Predictor::Impl {
  detail::PredictorCore core;  // kernels, per-type executors, decoder workers, arena
  SceneInputs inputs;
  NeighborGrid grid;  // the scene graph's neighbour search, indexed per predict()
  std::vector<int> type_of;
  std::vector<size_t> id_order;         // scratch of resolve()'s id check
  std::vector<unsigned char> selected;  // per scene agent: requested by only_agents
  std::vector<float> neighbor_scratch;

  explicit Impl(const Model& model) : inputs(model) {}

  Status prepare(const Model& model, const PredictorOptions& options);
  // predict()'s phases, in order.
  Status mark_selected(const Scene& scene, const PredictRequest& request);
  size_t batch_agents(const Scene& scene, int t, const Hyperparameters& h, const PredictRequest& request,
                      Prediction& out);
  Status encode(const Scene& scene, int t, int robot, const PredictorOptions& options, int PH, Prediction& out);
  Status fill_encoder_inputs(AgentRuntime& ar, const Scene& scene, int t, int robot, size_t max_neighbors, int PH);
};

Predictor::Predictor(std::shared_ptr<const Model> model, const PredictorOptions& options)
    : model_(std::move(model)), options_(options), impl_(std::make_unique<Impl>(*model_)) {}

Predictor::~Predictor() = default;

size_t Predictor::arena_bytes() const { return impl_->core.arena_bytes(); }

const char* Predictor::kernel_path() const { return impl_->core.k->name; }
Precision Predictor::precision() const { return impl_->core.precision; }
const std::string& Predictor::precision_note() const { return impl_->core.precision_note; }

Prediction Predictor::make_prediction() const {
  int max_x = 0;
  for (const auto& a : impl_->core.agents) max_x = std::max(max_x, a.X);
  const Hyperparameters& h = model_->hyperparameters;
  return Prediction(options_.max_agents, h.latent_n, h.latent_k, h.prediction_horizon, options_.max_samples, max_x);
}

// A function-try-block: an allocation or a decoder thread that fails anywhere in create()
// is a Status (exception_status.h), never an exception.
Result<std::unique_ptr<Predictor>> Predictor::create(std::shared_ptr<const Model> model,
                                                     const PredictorOptions& options) try {
  if (!model) return Status::InvalidArgument("no model");
  TRAJRT_RETURN_IF_ERROR(check_options(options));
  TRAJRT_RETURN_IF_ERROR(detail::PredictorCore::check_supported(model->hyperparameters));
  std::unique_ptr<Predictor> p(new (std::nothrow) Predictor(model, options));
  if (!p) return Status::Internal("out of memory");
  TRAJRT_RETURN_IF_ERROR(p->impl_->prepare(*model, options));
  return p;
} catch (...) {
  return detail::current_exception_status("Predictor::create");
}

// The core on the model's encoder graphs, then predict()'s scratch.
Status Predictor::Impl::prepare(const Model& model, const PredictorOptions& options) {
  const Hyperparameters& h = model.hyperparameters;
  const size_t max_agents = options.max_agents;
  TRAJRT_RETURN_IF_ERROR(core.select_kernels(options.kernel_path));
  core.agents.resize(model.graph().agents.size());
  size_t max_nbr_dim = 0;
  for (size_t ai = 0; ai < core.agents.size(); ++ai) {
    const AgentModel& def = model.graph().agents[ai];
    TRAJRT_RETURN_IF_ERROR(core.prepare_agent(ai, def, def.encoder, h, max_agents));
    AgentRuntime& ar = core.agents[ai];
    bind_scene_inputs(model, inputs, ar);
    for (int v : ar.in_edges)
      if (v >= 0) max_nbr_dim = std::max(max_nbr_dim, ar.encoder.size(v));
  }
  TRAJRT_RETURN_IF_ERROR(
      core.prepare_decoders({options.threads, options.spin_us, options.decoder_tile_rows, options.precision}, h));
  TRAJRT_RETURN_IF_ERROR(core.prepare_encoder_workers());
  TRAJRT_RETURN_IF_ERROR(core.allocate_arena());
  type_of.assign(max_agents, -1);
  id_order.assign(max_agents, 0);
  selected.assign(max_agents, 0);
  neighbor_scratch.resize(std::max<size_t>(max_nbr_dim, 1));
  grid.reserve(max_agents, inputs.grid_steps());
  return Status::Ok();
}

// ------------------------------------------------------------------ predict

Status Predictor::predict(const Scene& scene, int t, const PredictRequest& request, Prediction& out) {
  const detail::Deadline deadline = detail::Deadline::start(request.deadline_us);  // the budget covers the call
  Impl& im = *impl_;
  out.num_agents_ = 0;
  out.num_samples_ = 0;
  const Hyperparameters& h = model_->hyperparameters;
  if (out.capacity() < options_.max_agents || !detail::PredictionAccess::fits(out, h) ||
      out.max_samples_ < options_.max_samples)
    return Status::InvalidArgument("the Prediction was not made by this predictor's make_prediction()");
  TRAJRT_RETURN_IF_ERROR(detail::check_request(request, options_.max_samples));
  int robot = -1;
  TRAJRT_RETURN_IF_ERROR(im.inputs.resolve(scene, options_, t, im.type_of.data(), im.id_order.data(), robot));
  TRAJRT_RETURN_IF_ERROR(im.mark_selected(scene, request));
  const size_t slots = im.batch_agents(scene, t, h, request, out);
  // What the agents to predict need from the scene besides their tracks.
  for (const AgentRuntime& ar : im.core.agents) {
    if (ar.count == 0) continue;
    TRAJRT_RETURN_IF_ERROR(check_robot_future(scene, t, h.prediction_horizon, robot, ar));
    TRAJRT_RETURN_IF_ERROR(check_scene_map(scene, ar));
  }
  TRAJRT_RETURN_IF_ERROR(im.encode(scene, t, robot, options_, h.prediction_horizon, out));
  detail::DecodeContext ctx{im.core.rollouts,          *im.core.pool, scene, t, model_->environment.dt,
                            im.core.mode_order.data(), deadline};
  detail::finish_prediction(im.core.agents, request, ctx, out);
  out.num_agents_ = slots;
  out.num_samples_ = request.num_samples;
  return Status::Ok();
}

// `selected`: the scene agents request.only_agents names (when it names any).
Status Predictor::Impl::mark_selected(const Scene& scene, const PredictRequest& request) {
  if (!request.only_agents) return Status::Ok();
  std::fill(selected.begin(), selected.begin() + static_cast<long>(scene.num_agents), 0);
  for (size_t k = 0; k < request.num_only_agents; ++k) {
    if (request.only_agents[k] >= scene.num_agents)
      return Status::InvalidArgument("only_agents lists agent " + std::to_string(request.only_agents[k]) +
                                     " of a scene with " + std::to_string(scene.num_agents));
    selected[request.only_agents[k]] = 1;
  }
  return Status::Ok();
}

// Which agents are predicted: of a predicted type, present at t with enough history (and
// selected). Fills each type's batch and the Prediction's agent slots; returns the slots.
size_t Predictor::Impl::batch_agents(const Scene& scene, int t, const Hyperparameters& h, const PredictRequest& request,
                                     Prediction& out) {
  size_t slots = 0;
  for (AgentRuntime& ar : core.agents) ar.count = 0;
  for (size_t i = 0; i < scene.num_agents; ++i) {
    const AgentTrack& a = scene.agents[i];
    if (!SceneInputs::present(a, t) || t - a.first_timestep < h.minimum_history_length) continue;
    if (a.is_robot && h.incl_robot_node) continue;  // the robot conditions, it is not predicted
    if (request.only_agents && !selected[i]) continue;
    for (size_t ai = 0; ai < core.agents.size(); ++ai) {
      AgentRuntime& ar = core.agents[ai];
      if (ar.def->node_type != a.type) continue;
      ar.scene_index[ar.count] = i;
      ar.out_slot[ar.count] = static_cast<int>(slots);
      ar.fhi[ar.count] = inputs.first_history_index(a, t);
      ++ar.count;
      detail::PredictionAccess::agent(out, slots) = {i, static_cast<int>(ai), 0};
      ++slots;
    }
  }
  return slots;
}

// Encoders: one batch per agent type, on the pool's threads, then the Unicycle start states.
Status Predictor::Impl::encode(const Scene& scene, int t, int robot, const PredictorOptions& options, int PH,
                               Prediction& out) {
  inputs.index(scene, t, grid);
  for (AgentRuntime& ar : core.agents) {
    if (ar.count == 0) continue;
    TRAJRT_RETURN_IF_ERROR(fill_encoder_inputs(ar, scene, t, robot, options.max_neighbors, PH));
    core.encoder_workers.encode(ar, static_cast<size_t>(&ar - core.agents.data()), *core.pool);
    if (ar.unicycle) {
      detail::start_unicycle(ar, scene, t);  // the initial heading: velocity direction plus the learned correction
      for (size_t b = 0; b < ar.count; ++b)
        detail::PredictionAccess::agent(out, static_cast<size_t>(ar.out_slot[b])).initial_heading = ar.start[b].phi;
    }
  }
  return Status::Ok();
}

// Every encoder input row of `ar`'s batch from the scene: history, neighbours and edge
// mask, robot present and future, map patch.
Status Predictor::Impl::fill_encoder_inputs(AgentRuntime& ar, const Scene& scene, int t, int robot,
                                            size_t max_neighbors, int PH) {
  const int agent = static_cast<int>(&ar - core.agents.data());
  float* edge_ptrs[kMaxEdgeTypes];
  const size_t n_edges = ar.in_edges.size();
  for (size_t b = 0; b < ar.count; ++b) {
    for (size_t e = 0; e < n_edges; ++e)
      edge_ptrs[e] =
          ar.in_edges[e] < 0 ? nullptr : ar.encoder.value(ar.in_edges[e]) + b * ar.encoder.size(ar.in_edges[e]);
    float* mask = ar.in_mask < 0 ? nullptr : ar.encoder.value(ar.in_mask) + b;
    TRAJRT_RETURN_IF_ERROR(inputs.encoder_inputs(scene, type_of.data(), ar.scene_index[b], agent, t, max_neighbors,
                                                 ar.encoder.value(ar.in_history) + b * ar.encoder.size(ar.in_history),
                                                 edge_ptrs, mask, neighbor_scratch.data(), &grid));
    const AgentTrack& node = scene.agents[ar.scene_index[b]];
    if (ar.in_robot_future >= 0)
      inputs.robot_future(node, scene.agents[robot], agent, t, PH,
                          ar.encoder.value(ar.in_robot_present) + b * ar.encoder.size(ar.in_robot_present),
                          ar.encoder.value(ar.in_robot_future) + b * ar.encoder.size(ar.in_robot_future));
    if (ar.in_map >= 0)
      inputs.map_input(*scene.map, node, agent, t, ar.encoder.value(ar.in_map) + b * ar.encoder.size(ar.in_map));
  }
  return Status::Ok();
}

}  // namespace trajrt
