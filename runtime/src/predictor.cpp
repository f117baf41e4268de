#include "trajrt/predictor.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <string>

#include "agent_runtime.h"
#include "decoder_rollout.h"
#include "exception_status.h"
#include "precision_choice.h"
#include "prediction_access.h"
#include "prediction_writer.h"
#include "trajrt/dcheck.h"
#include "trajrt/scene_inputs.h"
#include "worker_pool.h"

namespace trajrt {

using detail::AgentRuntime;
using detail::DecodeJob;
using detail::DecoderRollout;
using detail::kMaxEdgeTypes;
using detail::kMaxHorizon;
using detail::RowKind;
using detail::value_floats;
using detail::WorkerPool;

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

struct AlignedArena {
  unsigned char* data = nullptr;
  size_t bytes = 0;
  void allocate(size_t n) {
    bytes = n;
    data = static_cast<unsigned char*>(std::aligned_alloc(64, std::max<size_t>(64, (n + 63) / 64 * 64)));
    if (data) std::memset(data, 0, n);
  }
  ~AlignedArena() { std::free(data); }
};

}  // namespace

struct Predictor::Impl {
  const kernels::KernelTable* k = nullptr;
  SceneInputs inputs;
  NeighborGrid grid;  // the scene graph's neighbour search, indexed per predict()
  std::vector<AgentRuntime> agents;
  std::vector<DecoderRollout> rollouts;  // one per worker thread
  std::unique_ptr<WorkerPool> pool;
  AlignedArena arena;
  std::vector<int> type_of;
  std::vector<size_t> id_order;         // scratch of resolve()'s id check
  std::vector<unsigned char> selected;  // per scene agent: requested by only_agents
  std::vector<float> neighbor_scratch;
  std::vector<int> order;  // [K] scratch for mode selection
  Precision precision = Precision::fp32;
  std::string precision_note;

  explicit Impl(const Model& model) : inputs(model) {}
};

Predictor::Predictor(std::shared_ptr<const Model> model, const PredictorOptions& options)
    : model_(std::move(model)), options_(options), impl_(std::make_unique<Impl>(*model_)) {}

Predictor::~Predictor() = default;

size_t Predictor::arena_bytes() const { return impl_->arena.bytes; }

const char* Predictor::kernel_path() const { return impl_->k->name; }
Precision Predictor::precision() const { return impl_->precision; }
const std::string& Predictor::precision_note() const { return impl_->precision_note; }

Prediction Predictor::make_prediction() const {
  int max_x = 0;
  for (const auto& a : impl_->agents) max_x = std::max(max_x, a.X);
  const Hyperparameters& h = model_->hyperparameters;
  return Prediction(options_.max_agents, h.latent_n, h.latent_k, h.prediction_horizon, options_.max_samples, max_x);
}

// A function-try-block: an allocation or a decoder thread that fails anywhere in create()
// is a Status (exception_status.h), never an exception.
Result<std::unique_ptr<Predictor>> Predictor::create(std::shared_ptr<const Model> model,
                                                     const PredictorOptions& options) try {
  if (!model) return Status::InvalidArgument("no model");
  if (options.max_agents == 0) return Status::InvalidArgument("max_agents must be at least 1");
  if (options.max_samples < 0) return Status::InvalidArgument("max_samples must not be negative");
  if (options.decoder_tile_rows == 0) return Status::InvalidArgument("decoder_tile_rows must be at least 1");
  const Hyperparameters& h = model->hyperparameters;
  if (h.prediction_horizon < 1 || h.prediction_horizon > kMaxHorizon)
    return Status::Unsupported("prediction_horizon = " + std::to_string(h.prediction_horizon) + " (1.." +
                               std::to_string(kMaxHorizon) + " supported)");
  if (h.gmm_components != 1)
    return Status::Unsupported("GMM_components = " + std::to_string(h.gmm_components) + " (only 1 is supported)");

  std::unique_ptr<Predictor> p(new (std::nothrow) Predictor(model, options));
  if (!p) return Status::Internal("out of memory");
  Impl& im = *p->impl_;
  im.k = kernels::select_kernels(options.kernel_path);
  if (!im.k)
    return Status::Unsupported(std::string("kernel path '") + options.kernel_path + "' is not available on this CPU");
  im.precision = choose_precision(options.precision, *im.k, &im.precision_note);
  const size_t max_agents = options.max_agents;
  const int PH = h.prediction_horizon;

  size_t total = 0;
  std::vector<size_t> offsets;
  im.agents.resize(model->graph().agents.size());
  size_t max_nbr_dim = 0;
  for (size_t ai = 0; ai < model->graph().agents.size(); ++ai) {
    const AgentModel& def = model->graph().agents[ai];
    AgentRuntime& ar = im.agents[ai];
    ar.def = &def;
    if (def.edge_types.size() > kMaxEdgeTypes)
      return Status::Unsupported(def.node_type + ": " + std::to_string(def.edge_types.size()) +
                                 " edge types; this runtime handles up to " + std::to_string(kMaxEdgeTypes));
    ar.unicycle = def.dynamics.kind == DynamicsKind::Unicycle;
    ar.linear = def.dynamics.kind == DynamicsKind::Linear;
    TRAJRT_DCHECK(!ar.unicycle || def.dynamics.initializer);  // the loader's Unicycle rule
    TRAJRT_RETURN_IF_ERROR(ar.encoder.prepare(def.encoder, max_agents, *im.k));
    if (ar.unicycle) TRAJRT_RETURN_IF_ERROR(ar.initializer.prepare(*def.dynamics.initializer, max_agents, *im.k));
    for (GraphExecutor* e : {&ar.encoder, &ar.initializer}) {
      offsets.push_back(total);
      total += (e->arena_bytes() + 63) / 64 * 64;
    }

    auto need = [&](int v, const char* what, const GraphDef& g) -> Status {
      if (v < 0) return Status::CorruptModel("graph '" + g.name + "' has no " + what);
      return Status::Ok();
    };
    const GraphDef& enc = def.encoder;
    ar.in_history = ar.encoder.input(ValueRole::NodeHistory);
    ar.in_mask = ar.encoder.input(ValueRole::EdgeMask);
    ar.out_condition = ar.encoder.output(ValueRole::Condition);
    ar.out_logits = ar.encoder.output(ValueRole::LatentLogits);
    TRAJRT_RETURN_IF_ERROR(need(ar.in_history, "NodeHistory input", enc));
    TRAJRT_RETURN_IF_ERROR(need(ar.out_condition, "Condition output", enc));
    TRAJRT_RETURN_IF_ERROR(need(ar.out_logits, "LatentLogits output", enc));
    ar.in_edges.assign(def.edge_types.size(), -1);
    for (int v : enc.inputs) {
      const ValueDef& vd = enc.values[static_cast<size_t>(v)];
      if (vd.role == ValueRole::EdgeNeighbors) {
        // The loader refuses an EdgeNeighbors value that names no edge type.
        TRAJRT_DCHECK(vd.edge_type >= 0 && static_cast<size_t>(vd.edge_type) < def.edge_types.size());
        ar.in_edges[static_cast<size_t>(vd.edge_type)] = v;
        max_nbr_dim = std::max(max_nbr_dim, ar.encoder.size(v));
      }
    }
    ar.in_robot_present = ar.encoder.input(ValueRole::RobotPresent);
    ar.in_robot_future = ar.encoder.input(ValueRole::RobotFuture);
    ar.in_map = ar.encoder.input(ValueRole::MapPatch);
    if ((ar.in_robot_present >= 0) != (ar.in_robot_future >= 0))
      return Status::CorruptModel("graph '" + enc.name + "': RobotPresent and RobotFuture come together");
    if (ar.in_robot_future >= 0) {
      const NodeTypeDef* robot_type = model->find_node_type(model->environment.robot_type);
      if (!robot_type) return Status::CorruptModel("the model reads a robot future but names no robot type");
      ar.Dr = static_cast<int>(robot_type->state.size());
      if (ar.encoder.size(ar.in_robot_present) != static_cast<size_t>(ar.Dr) ||
          ar.encoder.size(ar.in_robot_future) != static_cast<size_t>(ar.Dr * h.prediction_horizon))
        return Status::CorruptModel("graph '" + enc.name + "': robot inputs are not [" + std::to_string(ar.Dr) +
                                    "] and [prediction_horizon, " + std::to_string(ar.Dr) + "]");
    }
    if (ar.in_map >= 0) {
      if (!def.map_encoder)
        return Status::CorruptModel(def.node_type + ": the encoder reads a map but has no map spec");
      const MapEncoderDef& m = *def.map_encoder;
      const auto& shape = enc.values[static_cast<size_t>(ar.in_map)].shape;
      if (m.patch_size.size() != 4 || shape.size() != 3 || shape[0] != m.map_channels ||
          shape[1] != m.patch_size[1] + m.patch_size[3] || shape[2] != m.patch_size[0] + m.patch_size[2] ||
          m.heading_state_index < 0 || m.heading_state_index >= static_cast<int>(def.state.size()))
        return Status::CorruptModel(def.node_type + ": the MapPatch input does not match the map encoder spec");
    }
    ar.T = enc.values[static_cast<size_t>(ar.in_history)].shape[0];
    ar.D = enc.values[static_cast<size_t>(ar.in_history)].shape[1];
    ar.X = static_cast<int>(ar.encoder.size(ar.out_condition));
    ar.K = static_cast<int>(ar.encoder.size(ar.out_logits));
    if (ar.T != im.inputs.history_steps())
      return Status::CorruptModel("graph '" + enc.name + "': NodeHistory has " + std::to_string(ar.T) +
                                  " rows; maximum_history_length + 1 = " + std::to_string(im.inputs.history_steps()));
    TRAJRT_RETURN_IF_ERROR(detail::bind_latents(ar, h, enc.name));

    TRAJRT_RETURN_IF_ERROR(detail::bind_decoder(ar, def));
    const GraphDef& ds = def.decoder_step;
    if (ar.ds_robot >= 0 && (ar.in_robot_future < 0 || value_floats(ds, ar.ds_robot) != static_cast<size_t>(ar.Dr)))
      return Status::CorruptModel(def.node_type + ": the decoder reads robot rows the encoder does not have");
    if (ar.unicycle) {
      ar.ii_x = ar.initializer.input(ValueRole::Condition);
      ar.ii_phi = ar.initializer.input(ValueRole::VelocityHeading);
      ar.io_correction = ar.initializer.output(ValueRole::HeadingCorrection);
      // The loader's Unicycle rule: the initializer reads [x, heading] and writes one value.
      TRAJRT_DCHECK(ar.ii_x >= 0 && ar.ii_phi >= 0 && ar.io_correction >= 0 &&
                    ar.initializer.size(ar.ii_x) == static_cast<size_t>(ar.X) && ar.initializer.size(ar.ii_phi) == 1 &&
                    ar.initializer.size(ar.io_correction) == 1);
    }
    detail::reserve_batch(ar, max_agents);
  }

  // One decoder per worker thread, each with its own region of the arena.
  auto pool = WorkerPool::create(options.threads, options.spin_us);
  if (!pool.ok()) return pool.status();
  im.pool = std::move(*pool);
  TRAJRT_RETURN_IF_ERROR(detail::prepare_rollouts(im.rollouts, static_cast<size_t>(options.threads), im.agents,
                                                  options.decoder_tile_rows, PH, *im.k, im.precision, offsets, total));

  im.arena.allocate(total);
  if (!im.arena.data && total) return Status::Internal("cannot allocate the " + std::to_string(total) + "-byte arena");
  size_t next = 0;
  for (AgentRuntime& ar : im.agents)
    for (GraphExecutor* e : {&ar.encoder, &ar.initializer}) e->bind(im.arena.data + offsets[next++]);
  for (DecoderRollout& r : im.rollouts) r.bind(im.arena.data + offsets[next++]);

  im.type_of.assign(max_agents, -1);
  im.id_order.assign(max_agents, 0);
  im.selected.assign(max_agents, 0);
  im.neighbor_scratch.resize(std::max<size_t>(max_nbr_dim, 1));
  im.grid.reserve(max_agents, im.inputs.grid_steps());
  im.order.resize(static_cast<size_t>(h.joint_modes()));
  return p;
} catch (...) {
  return detail::current_exception_status("Predictor::create");
}

// ------------------------------------------------------------------ predict

Status Predictor::predict(const Scene& scene, int t, const PredictRequest& request, Prediction& out) {
  const detail::Deadline deadline = detail::Deadline::start(request.deadline_us);  // the budget covers the call
  Impl& im = *impl_;
  out.num_agents_ = 0;
  out.num_samples_ = 0;
  const Hyperparameters& h = model_->hyperparameters;
  const int PH = h.prediction_horizon;
  if (out.capacity() < options_.max_agents || !detail::PredictionAccess::fits(out, h) ||
      out.max_samples_ < options_.max_samples)
    return Status::InvalidArgument("the Prediction was not made by this predictor's make_prediction()");
  TRAJRT_RETURN_IF_ERROR(detail::check_request(request, options_.max_samples));
  int robot = -1;
  TRAJRT_RETURN_IF_ERROR(im.inputs.resolve(scene, options_, t, im.type_of.data(), im.id_order.data(), robot));

  // Which agents are predicted: of a predicted type, present at t with enough history.
  if (request.only_agents) {
    std::fill(im.selected.begin(), im.selected.begin() + static_cast<long>(scene.num_agents), 0);
    for (size_t k = 0; k < request.num_only_agents; ++k) {
      if (request.only_agents[k] >= scene.num_agents)
        return Status::InvalidArgument("only_agents lists agent " + std::to_string(request.only_agents[k]) +
                                       " of a scene with " + std::to_string(scene.num_agents));
      im.selected[request.only_agents[k]] = 1;
    }
  }
  size_t slots = 0;
  for (size_t ai = 0; ai < im.agents.size(); ++ai) im.agents[ai].count = 0;
  for (size_t i = 0; i < scene.num_agents; ++i) {
    const AgentTrack& a = scene.agents[i];
    if (!SceneInputs::present(a, t) || t - a.first_timestep < h.minimum_history_length) continue;
    if (a.is_robot && h.incl_robot_node) continue;  // the robot conditions, it is not predicted
    if (request.only_agents && !im.selected[i]) continue;
    for (size_t ai = 0; ai < im.agents.size(); ++ai) {
      AgentRuntime& ar = im.agents[ai];
      if (ar.def->node_type != a.type) continue;
      ar.scene_index[ar.count] = i;
      ar.out_slot[ar.count] = static_cast<int>(slots);
      ar.fhi[ar.count] = im.inputs.first_history_index(a, t);
      ++ar.count;
      out.agents_[slots] = {i, static_cast<int>(ai), 0};
      ++slots;
    }
  }

  // What the agents to predict need from the scene besides their tracks.
  for (const AgentRuntime& ar : im.agents) {
    if (ar.count == 0) continue;
    if (ar.needs_robot()) {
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
    }
    if (ar.in_map >= 0) {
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
    }
  }

  // Encoders: one batch per agent type.
  im.inputs.index(scene, t, im.grid);
  for (AgentRuntime& ar : im.agents) {
    if (ar.count == 0) continue;
    const int agent = static_cast<int>(&ar - im.agents.data());
    float* edge_ptrs[kMaxEdgeTypes];
    const size_t n_edges = ar.in_edges.size();
    for (size_t b = 0; b < ar.count; ++b) {
      for (size_t e = 0; e < n_edges; ++e)
        edge_ptrs[e] =
            ar.in_edges[e] < 0 ? nullptr : ar.encoder.value(ar.in_edges[e]) + b * ar.encoder.size(ar.in_edges[e]);
      float* mask = ar.in_mask < 0 ? nullptr : ar.encoder.value(ar.in_mask) + b;
      TRAJRT_RETURN_IF_ERROR(im.inputs.encoder_inputs(
          scene, im.type_of.data(), ar.scene_index[b], static_cast<int>(&ar - im.agents.data()), t,
          options_.max_neighbors, ar.encoder.value(ar.in_history) + b * ar.encoder.size(ar.in_history), edge_ptrs, mask,
          im.neighbor_scratch.data(), &im.grid));
      const AgentTrack& node = scene.agents[ar.scene_index[b]];
      if (ar.in_robot_future >= 0)
        im.inputs.robot_future(node, scene.agents[robot], agent, t, PH,
                               ar.encoder.value(ar.in_robot_present) + b * ar.encoder.size(ar.in_robot_present),
                               ar.encoder.value(ar.in_robot_future) + b * ar.encoder.size(ar.in_robot_future));
      if (ar.in_map >= 0)
        im.inputs.map_input(*scene.map, node, agent, t, ar.encoder.value(ar.in_map) + b * ar.encoder.size(ar.in_map));
    }
    ar.encoder.run(ar.count, ar.fhi.data());
    if (ar.unicycle) {
      detail::start_unicycle(ar, scene, t);  // the initial heading: velocity direction plus the learned correction
      for (size_t b = 0; b < ar.count; ++b)
        out.agents_[static_cast<size_t>(ar.out_slot[b])].initial_heading = ar.start[b].phi;
    }
  }

  detail::DecodeContext ctx{im.rollouts, *im.pool, scene, t, model_->environment.dt, im.order.data(), deadline};
  detail::finish_prediction(im.agents, request, ctx, out);
  out.num_agents_ = slots;
  out.num_samples_ = request.num_samples;
  return Status::Ok();
}

}  // namespace trajrt
