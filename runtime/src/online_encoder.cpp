#include "online_encoder.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <string>

#include "precision_choice.h"
#include "prediction_access.h"
#include "prediction_writer.h"
#include "predictor_core.h"
#include "trajrt/dcheck.h"
#include "trajrt/scene_inputs.h"

namespace trajrt::detail {
namespace {

// What value v of g is computed from: the edge type of an EdgeNeighbors input it reads
// (-1 if none), whether it reads the node history, whether it reads any other input.
struct Lineage {
  int edge = -1;
  bool history = false, other = false;
};

Lineage lineage(const GraphDef& g, int v) {
  std::vector<int> producer(g.values.size(), -1);
  for (size_t i = 0; i < g.ops.size(); ++i)
    for (int o : g.ops[i].outputs) producer[static_cast<size_t>(o)] = static_cast<int>(i);
  Lineage l;
  std::vector<unsigned char> visited(g.values.size(), 0);
  std::vector<int> stack{v};
  while (!stack.empty()) {
    const int x = stack.back();
    stack.pop_back();
    if (visited[static_cast<size_t>(x)]) continue;
    visited[static_cast<size_t>(x)] = 1;
    const ValueDef& vd = g.values[static_cast<size_t>(x)];
    if (producer[static_cast<size_t>(x)] < 0) {
      if (vd.role == ValueRole::NodeHistory)
        l.history = true;
      else if (vd.role == ValueRole::EdgeNeighbors)
        l.edge = vd.edge_type;
      else
        l.other = true;
      continue;
    }
    for (int in : g.ops[static_cast<size_t>(producer[static_cast<size_t>(x)])].inputs) stack.push_back(in);
  }
  return l;
}

// The bi-rnn influence: LSTM `lstm_op` of the one-step graph g reads a Stack of the
// edge-type encodings (the converter's encode_total_edge_influence 'bi-rnn').
Status plan_birnn(const GraphDef& original, GraphDef& g, size_t lstm_op, size_t n_edges, size_t max_rows,
                  OnlineBiRnn& birnn, std::vector<int>& edge_encoding) {
  const int seq = g.ops[lstm_op].inputs.empty() ? -1 : g.ops[lstm_op].inputs[0];
  size_t stack = lstm_op;
  for (size_t j = 0; j < lstm_op; ++j)
    if (g.ops[j].kind == OpKind::Stack && !g.ops[j].outputs.empty() && g.ops[j].outputs[0] == seq) stack = j;
  if (stack == lstm_op)
    return Status::Unsupported("LSTM '" + g.ops[lstm_op].name +
                               "' is bidirectional and reads neither the "
                               "history nor a Stack of edge-type encodings");
  std::vector<int> stack_edge;
  for (int v : g.ops[stack].inputs) stack_edge.push_back(lineage(original, v).edge);
  TRAJRT_RETURN_IF_ERROR(birnn.prepare(g, stack, lstm_op, stack_edge, n_edges, max_rows, max_rows));
  for (size_t k = 0; k < stack_edge.size(); ++k)
    edge_encoding[static_cast<size_t>(stack_edge[k])] = g.ops[stack].inputs[k];
  return Status::Ok();
}

}  // namespace

OnlineEncoder::~OnlineEncoder() = default;

Result<std::unique_ptr<OnlineEncoder>> OnlineEncoder::create(const Model& model, const OnlineOptions& options) {
  std::unique_ptr<OnlineEncoder> enc(new (std::nothrow) OnlineEncoder());
  if (!enc) return Status::Internal("out of memory");
  OnlineEncoder& e = *enc;
  e.model_ = &model;
  e.options_ = options;
  const Hyperparameters& h = model.hyperparameters;
  TRAJRT_RETURN_IF_ERROR(PredictorCore::check_supported(h));
  TRAJRT_RETURN_IF_ERROR(e.core_.select_kernels(options.kernel_path));
  e.inputs_ = std::make_unique<SceneInputs>(model);
  e.core_.agents.resize(model.graph().agents.size());
  e.plans_.resize(model.graph().agents.size());
  for (size_t ai = 0; ai < model.graph().agents.size(); ++ai) TRAJRT_RETURN_IF_ERROR(e.prepare_type(ai));
  e.reserve_state();
  TRAJRT_RETURN_IF_ERROR(
      e.core_.prepare_decoders({options.threads, options.spin_us, options.decoder_tile_rows, options.precision}, h));
  TRAJRT_RETURN_IF_ERROR(e.core_.allocate_arena());
  return enc;
}

// Agent type ai: its one-step encoder graph, the core's executors on it, the standardization.
Status OnlineEncoder::prepare_type(size_t ai) {
  const AgentModel& def = model_->graph().agents[ai];
  TypePlan& plan = plans_[ai];
  const size_t max_rows = options_.max_agents;
  // Before the rewrite, which plans per edge type.
  TRAJRT_RETURN_IF_ERROR(PredictorCore::check_agent_supported(def));
  if (def.encoder.find_input(ValueRole::RobotFuture) >= 0 || def.decoder_step.find_input(ValueRole::RobotStep) >= 0)
    return Status::Unsupported(def.node_type +
                               ": the incremental online mode does not run robot-conditioned models "
                               "(the original's online scene has no robot); use the window mode");
  TRAJRT_RETURN_IF_ERROR(plan_one_step_graph(def, max_rows, plan));
  TRAJRT_RETURN_IF_ERROR(core_.prepare_agent(ai, def, *plan.graph, model_->hyperparameters, max_rows));
  plan_standardization(*model_, def, plan);
  plan.rows_view.assign(max_rows, 0);
  plan.edge_present.assign(max_rows * kMaxEdgeTypes, 0);
  return Status::Ok();
}

// The one-step graph: sequence values (the histories and what is computed from them) get
// one row, every LSTM over them one step from a carried state, the attention over edge
// types a key mask, the bi-rnn influence its own runner.
Status OnlineEncoder::plan_one_step_graph(const AgentModel& def, size_t max_rows, TypePlan& plan) {
  const int T = model_->hyperparameters.maximum_history_length + 1;
  const std::string who = def.node_type + ": ";
  plan.graph = std::make_unique<GraphDef>(def.encoder);
  GraphDef& g = *plan.graph;
  g.name += "/online";
  std::vector<unsigned char> seq(g.values.size(), 0);
  auto shorten = [&](int v) -> Status {
    auto& shape = g.values[static_cast<size_t>(v)].shape;
    if (shape.size() != 2 || shape[0] != T)
      return Status::Unsupported(who + "sequence value '" + g.values[static_cast<size_t>(v)].name +
                                 "' is not [maximum_history_length + 1, D]");
    shape[0] = 1;
    seq[static_cast<size_t>(v)] = 1;
    return Status::Ok();
  };
  for (int v : g.inputs) {
    const ValueRole r = g.values[static_cast<size_t>(v)].role;
    if (r == ValueRole::NodeHistory || r == ValueRole::EdgeNeighbors) TRAJRT_RETURN_IF_ERROR(shorten(v));
  }
  plan.edge_encoding.assign(def.edge_types.size(), -1);
  for (size_t i = 0; i < g.ops.size(); ++i) {
    OpNode& op = g.ops[i];
    const bool reads_seq =
        std::any_of(op.inputs.begin(), op.inputs.end(), [&](int v) { return seq[static_cast<size_t>(v)] != 0; });
    if (op.kind == OpKind::LSTM && !reads_seq && std::get<LstmAttrs>(op.attrs).bidirectional) {
      if (Status s = plan_birnn(def.encoder, g, i, def.edge_types.size(), max_rows, plan.birnn, plan.edge_encoding);
          !s.ok())
        return Status(s.code(), who + s.message());
      continue;
    }
    if (op.kind == OpKind::LSTM) {
      if (!reads_seq) return Status::Unsupported(who + "LSTM '" + op.name + "' does not read the history");
      TRAJRT_RETURN_IF_ERROR(plan_lstm_carry(def, i, max_rows, plan));
      continue;
    }
    if (reads_seq)
      for (int o : op.outputs) TRAJRT_RETURN_IF_ERROR(shorten(o));
    if (op.kind == OpKind::AdditiveAttention) TRAJRT_RETURN_IF_ERROR(plan_attention_mask(def, i, max_rows, plan));
  }
  // The influence's inputs outlive the run (edge_encoding(), for checks).
  for (int v : plan.edge_encoding)
    if (v >= 0 && std::find(g.outputs.begin(), g.outputs.end(), v) == g.outputs.end()) g.outputs.push_back(v);
  return Status::Ok();
}

// LSTM op i over the history (or one edge type's neighbours): one step from a carried state.
Status OnlineEncoder::plan_lstm_carry(const AgentModel& def, size_t i, size_t max_rows, TypePlan& plan) {
  OpNode& op = plan.graph->ops[i];
  auto& a = std::get<LstmAttrs>(op.attrs);
  const std::string who = def.node_type + ": ";
  if (a.bidirectional || a.output != LstmOutput::LastHidden)
    return Status::Unsupported(who + "LSTM '" + op.name + "' is bidirectional or returns its states");
  const Lineage l = lineage(def.encoder, op.inputs[0]);
  if (l.other) return Status::Unsupported(who + "LSTM '" + op.name + "' reads more than the histories");
  a.start = LstmStart::Zero;  // one step from the carried state; the run's first indices are the bi-rnn's
  LstmCarry c;
  c.op = i;
  c.edge = l.edge;
  c.hidden = static_cast<size_t>(a.hidden_size);
  c.h.assign(max_rows * c.hidden, 0.f);
  c.c.assign(max_rows * c.hidden, 0.f);
  plan.lstms.push_back(std::move(c));
  return Status::Ok();
}

// AdditiveAttention op i over the edge-type encodings: a key is masked while its type has
// no neighbours.
Status OnlineEncoder::plan_attention_mask(const AgentModel& def, size_t i, size_t max_rows, TypePlan& plan) {
  const OpNode& op = plan.graph->ops[i];
  AttentionMask m;
  m.op = i;
  for (size_t k = 1; k < op.inputs.size(); ++k) {
    const Lineage l = lineage(def.encoder, op.inputs[k]);
    if (l.edge < 0)
      return Status::Unsupported(def.node_type + ": attention key of '" + op.name + "' is not an edge encoding");
    m.key_edge.push_back(l.edge);
    plan.edge_encoding[static_cast<size_t>(l.edge)] = op.inputs[k];
  }
  m.present.assign(max_rows * m.key_edge.size(), 0);
  plan.attention.push_back(std::move(m));
  return Status::Ok();
}

// Standardization of the one-step inputs: the node type's std, and per edge type the
// neighbour type's with the attention radius for the positions. The loader guarantees
// both node types are the environment's.
void OnlineEncoder::plan_standardization(const Model& model, const AgentModel& def, TypePlan& plan) {
  const NodeTypeDef* nt = model.find_node_type(def.node_type);
  TRAJRT_DCHECK(nt);
  plan.input_std = nt->std_dev;
  for (const EdgeTypeDef& et : def.edge_types) {
    const NodeTypeDef* dst = model.find_node_type(et.dst);
    TRAJRT_DCHECK(dst);
    std::vector<float> s = dst->std_dev;
    s[0] = s[1] = et.attention_radius;
    plan.edge_std.push_back(std::move(s));
  }
}

// Carried state per tracked agent (the largest type's block) and the per-step scratch.
void OnlineEncoder::reserve_state() {
  const size_t max_rows = options_.max_agents;
  for (TypePlan& plan : plans_) {
    size_t at = 0;
    for (LstmCarry& c : plan.lstms) c.offset = at, at += 2 * c.hidden;
    state_floats_ = std::max(state_floats_, at);
  }
  state_.assign(max_rows * std::max<size_t>(state_floats_, 1), 0.f);
  hist_steps_.assign(max_rows, 0);
  edge_steps_.assign(max_rows * kMaxEdgeTypes, 0);
  nbr_index_.assign(max_rows, 0);
  nbr_scaling_.assign(max_rows, 0.f);
  grid_.reserve(max_rows, inputs_->grid_steps());
}

Status OnlineEncoder::check_frame(const Frame& frame, const SceneMap* map) const {
  for (size_t i = 0; i < frame.num_agents; ++i)
    for (const AgentRuntime& ar : core_.agents)
      if (ar.in_map >= 0 && ar.def->node_type == frame.agents[i].type && !frame.agents[i].is_robot) {
        const MapEncoderDef& m = *ar.def->map_encoder;
        if (!map || !map->data || map->channels != m.map_channels || map->size_x <= 0 || map->size_y <= 0)
          return Status::InvalidArgument("map missing: the model encodes a map for " + ar.def->node_type +
                                         " (OnlinePredictor::set_map with " + std::to_string(m.map_channels) +
                                         " layers)");
        return Status::Ok();
      }
  return Status::Ok();
}

int OnlineEncoder::edge_steps(size_t slot, size_t edge) const {
  return edge < kMaxEdgeTypes ? edge_steps_[slot * kMaxEdgeTypes + edge] : -1;
}

const float* OnlineEncoder::edge_encoding(size_t agent, size_t view, size_t edge) const {
  if (agent >= plans_.size() || edge >= plans_[agent].edge_encoding.size()) return nullptr;
  const TypePlan& plan = plans_[agent];
  const int v = plan.edge_encoding[edge];
  for (size_t b = 0; b < plan.rows && v >= 0; ++b)
    if (plan.rows_view[b] == view)
      return core_.agents[agent].encoder.value(v) + b * core_.agents[agent].encoder.size(v);
  return nullptr;
}

// Row `row` of agent type `agent`'s batch: the node's one-step inputs, which edge types have
// neighbours now, and its carried LSTM states.
void OnlineEncoder::fill_row(size_t agent, size_t row, const Scene& scene, const int* type_of, const OnlineNode* nodes,
                             int t) {
  AgentRuntime& ar = core_.agents[agent];
  TypePlan& plan = plans_[agent];
  const size_t D = static_cast<size_t>(ar.D);
  const size_t v = plan.rows_view[row];
  const OnlineNode& node = nodes[v];
  float* block = &state_[node.slot * std::max<size_t>(state_floats_, 1)];
  if (node.fresh) {
    std::fill(block, block + state_floats_, 0.f);
    hist_steps_[node.slot] = 0;
    std::fill(&edge_steps_[node.slot * kMaxEdgeTypes], &edge_steps_[node.slot * kMaxEdgeTypes] + kMaxEdgeTypes, 0);
    if (plan.birnn.active()) plan.birnn.reset(node.slot);
  }
  const AgentTrack& track = scene.agents[v];
  const double* s = SceneInputs::state_at(track, t);
  // The node's input: (s_t - [x_t, y_t, 0, ...]) / std, positions 0, NaN -> 0.
  float* in = ar.encoder.value(ar.in_history) + row * D;
  for (size_t d = 0; d < D; ++d) {
    const float x = d < 2 ? 0.f : static_cast<float>(s[d]) / plan.input_std[d];
    in[d] = std::isnan(x) ? 0.f : x;
  }
  unsigned char* present = &plan.edge_present[row * kMaxEdgeTypes];
  for (size_t e = 0; e < ar.in_edges.size(); ++e) {
    present[e] = 0;
    if (ar.in_edges[e] < 0) continue;
    const size_t Dn = plan.edge_std[e].size();
    float* out = ar.encoder.value(ar.in_edges[e]) + row * Dn;
    std::fill(out, out + Dn, 0.f);
    if (!node.present) continue;
    const size_t n = inputs_->neighbors(scene, type_of, v, static_cast<int>(agent), static_cast<int>(e), t,
                                        nbr_index_.data(), nbr_scaling_.data(), nbr_index_.size(), &grid_);
    const size_t shared = std::min(Dn, static_cast<size_t>(track.state_dim));
    for (size_t k = 0; k < n; ++k) {
      const double* nb = SceneInputs::state_at(scene.agents[nbr_index_[k]], t);
      for (size_t d = 0; d < Dn; ++d) {
        const float rel = d < shared ? static_cast<float>(s[d]) : 0.f;
        out[d] += (static_cast<float>(nb[d]) - rel) / plan.edge_std[e][d];
      }
    }
    inputs_->finish_neighbor_combine(n, out, Dn);
    present[e] = n > 0 ? 1 : 0;
  }
  if (ar.in_mask >= 0)
    ar.encoder.value(ar.in_mask)[row] = node.present ? inputs_->edge_mask(scene, type_of, v, t, &grid_) : 0.f;
  if (ar.in_map >= 0) {
    float* m = ar.encoder.value(ar.in_map) + row * ar.encoder.size(ar.in_map);
    if (node.present && scene.map)
      inputs_->map_input(*scene.map, track, static_cast<int>(agent), t, m);
    else
      std::fill(m, m + ar.encoder.size(ar.in_map), 0.f);
  }
  for (AttentionMask& am : plan.attention)
    for (size_t k = 0; k < am.key_edge.size(); ++k)
      am.present[row * am.key_edge.size() + k] = present[static_cast<size_t>(am.key_edge[k])];
  if (plan.birnn.active()) plan.birnn.update(node.slot, row, present);
  for (LstmCarry& c : plan.lstms) {
    std::memcpy(&c.h[row * c.hidden], block + c.offset, c.hidden * sizeof(float));
    std::memcpy(&c.c[row * c.hidden], block + c.offset + c.hidden, c.hidden * sizeof(float));
  }
}

// Runs the one-step graph on the filled rows and keeps the new LSTM states.
void OnlineEncoder::run_encoder(AgentRuntime& ar, TypePlan& plan, const OnlineNode* nodes) {
  const size_t rows = plan.rows;
  for (LstmCarry& c : plan.lstms) {
    OpState& st = ar.encoder.op_state(c.op);
    st.carry_h = c.h.data();
    st.carry_c = c.c.data();
  }
  for (AttentionMask& am : plan.attention) ar.encoder.op_state(am.op).key_mask = am.present.data();
  if (plan.birnn.active()) {  // the Stack is this step's ordered sequence (OnlineBiRnn)
    const size_t stack = plan.birnn.stack_op();
    ar.encoder.run_ops(rows, nullptr, 0, stack);
    plan.birnn.gather(ar.encoder, rows);
    ar.encoder.run_ops(rows, plan.birnn.first_index(), stack + 1, plan.graph->ops.size());
  } else {
    ar.encoder.run(rows, nullptr);
  }
  // Keep the new states: the history LSTM always, an edge-type LSTM only when it ran
  // (its type had neighbours); otherwise its stale state stays.
  for (size_t b = 0; b < rows; ++b) {
    const OnlineNode& node = nodes[plan.rows_view[b]];
    float* block = &state_[node.slot * std::max<size_t>(state_floats_, 1)];
    const unsigned char* present = &plan.edge_present[b * kMaxEdgeTypes];
    for (LstmCarry& c : plan.lstms) {
      if (c.edge >= 0 && !present[c.edge]) continue;
      std::memcpy(block + c.offset, &c.h[b * c.hidden], c.hidden * sizeof(float));
      std::memcpy(block + c.offset + c.hidden, &c.c[b * c.hidden], c.hidden * sizeof(float));
    }
    ++hist_steps_[node.slot];
    for (size_t e = 0; e < ar.in_edges.size(); ++e) edge_steps_[node.slot * kMaxEdgeTypes + e] += present[e];
  }
}

void OnlineEncoder::encode(const Scene& scene, const int* type_of, const OnlineNode* nodes, int t) {
  inputs_->index(scene, t, grid_);
  for (size_t ai = 0; ai < core_.agents.size(); ++ai) {
    AgentRuntime& ar = core_.agents[ai];
    TypePlan& plan = plans_[ai];
    // Rows: the nodes predicted now first (the decoder reads rows 0..count), then the
    // nodes kept after leaving (their LSTMs step on a zero input).
    size_t rows = 0;
    for (int pass = 0; pass < 2; ++pass)
      for (size_t v = 0; v < scene.num_agents; ++v) {
        const OnlineNode& n = nodes[v];
        if (n.agent != static_cast<int>(ai) || n.robot || n.present != (pass == 0)) continue;
        plan.rows_view[rows++] = v;
      }
    plan.rows = rows;
    size_t predicted = 0;
    for (size_t b = 0; b < rows; ++b) predicted += nodes[plan.rows_view[b]].present ? 1 : 0;
    ar.count = predicted;
    if (rows == 0) continue;
    for (size_t b = 0; b < rows; ++b) fill_row(ai, b, scene, type_of, nodes, t);
    run_encoder(ar, plan, nodes);
    for (size_t b = 0; b < ar.count; ++b) ar.scene_index[b] = plan.rows_view[b];
    if (ar.unicycle && ar.count > 0) start_unicycle(ar, scene, t);
  }
  // Prediction slots: by agent type, then scene order (as the offline Predictor).
  int slot = 0;
  for (AgentRuntime& ar : core_.agents)
    for (size_t b = 0; b < ar.count; ++b) ar.out_slot[b] = slot++;
  last_scene_ = scene;
  last_t_ = t;
  encoded_ = true;
}

Prediction OnlineEncoder::make_prediction() const {
  int max_x = 0;
  for (const AgentRuntime& a : core_.agents) max_x = std::max(max_x, a.X);
  const Hyperparameters& h = model_->hyperparameters;
  return Prediction(options_.max_agents, h.latent_n, h.latent_k, h.prediction_horizon, options_.max_samples, max_x);
}

Status OnlineEncoder::predict(const PredictRequest& request, Prediction& out) {
  const Deadline deadline = Deadline::start(request.deadline_us);  // step() encoded already: the decoder's budget
  using PA = PredictionAccess;
  PA::set_counts(out, 0, 0);
  const Hyperparameters& h = model_->hyperparameters;
  if (out.capacity() < options_.max_agents || !PA::fits(out, h) || PA::max_samples(out) < options_.max_samples)
    return Status::InvalidArgument("the Prediction was not made by this predictor's make_prediction()");
  TRAJRT_RETURN_IF_ERROR(check_request(request, options_.max_samples));
  if (request.only_agents)
    return Status::InvalidArgument("the incremental online mode predicts every present agent (no only_agents)");
  if (!encoded_) return Status::InvalidArgument("predict() before the first step()");
  size_t slots = 0;
  for (size_t ai = 0; ai < core_.agents.size(); ++ai) {
    const AgentRuntime& ar = core_.agents[ai];
    for (size_t b = 0; b < ar.count; ++b) {
      const size_t slot = static_cast<size_t>(ar.out_slot[b]);
      AgentPrediction& ap = PA::agent(out, slot);
      ap = AgentPrediction{};
      ap.scene_index = ar.scene_index[b];
      ap.agent_type = static_cast<int>(ai);
      if (ar.unicycle) ap.initial_heading = ar.start[b].phi;  // as the offline Predictor reports it
      ++slots;
    }
  }
  DecodeContext ctx{core_.rollouts,          *core_.pool, last_scene_, last_t_, model_->environment.dt,
                    core_.mode_order.data(), deadline};
  finish_prediction(core_.agents, request, ctx, out);
  PA::set_counts(out, slots, request.num_samples);
  return Status::Ok();
}

}  // namespace trajrt::detail
