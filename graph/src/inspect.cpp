#include "trajrt/inspect.h"

#include "trajrt/graph_rewrites.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>
#include <variant>

namespace trajrt {
namespace {

std::string shape_str(const std::vector<int>& s) {
  std::string out = "[";
  for (size_t i = 0; i < s.size(); ++i) out += (i ? "," : "") + std::to_string(s[i]);
  return out + "]";
}

std::string state_str(const std::vector<StateDim>& state) {
  std::string out;
  for (const StateDim& d : state) out += (out.empty() ? "" : " ") + d.quantity + "." + d.axis;
  return out.empty() ? "(none)" : out;
}

template <typename T>
std::string list_str(const std::vector<T>& v) {
  std::ostringstream os;
  os << "[";
  for (size_t i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v[i];
  os << "]";
  return os.str();
}

const char* yes_no(bool b) { return b ? "yes" : "no"; }

template <class... Fs>
struct Overloaded : Fs... {
  using Fs::operator()...;
};
template <class... Fs>
Overloaded(Fs...) -> Overloaded<Fs...>;

// "in 6, out 32, bias" etc.; empty for kinds without attrs.
std::string attrs_str(const OpAttrs& attrs) {
  std::ostringstream os;
  std::visit(Overloaded{
                 [&](std::monostate) {},
                 [&](const LinearAttrs& a) {
                   os << "in " << a.in_features << ", out " << a.out_features << (a.bias ? ", bias" : ", no bias");
                 },
                 [&](const LstmAttrs& a) {
                   os << "input " << a.input_size << ", hidden " << a.hidden_size << ", "
                      << (a.bidirectional ? "bidirectional" : "unidirectional") << ", start "
                      << fb::EnumNameLstmStart(a.start) << ", output " << fb::EnumNameLstmOutput(a.output)
                      << (a.initial_state ? ", initial state" : "");
                 },
                 [&](const GruCellAttrs& a) { os << "input " << a.input_size << ", hidden " << a.hidden_size; },
                 [&](const LeakyReluAttrs& a) { os << "negative_slope " << a.negative_slope; },
                 [&](const Conv2dAttrs& a) {
                   os << "in " << a.in_channels << ", out " << a.out_channels << ", kernel " << a.kernel[0] << "x"
                      << a.kernel[1] << ", stride " << a.stride[0] << "x" << a.stride[1] << ", padding " << a.padding[0]
                      << "x" << a.padding[1];
                 },
                 [&](const AttentionAttrs& a) {
                   os << "key " << a.key_size << ", query " << a.query_size << ", hidden " << a.hidden_size;
                 },
             },
             attrs);
  return os.str();
}

std::string value_str(const GraphDef& g, int v) {
  const ValueDef& val = g.values[static_cast<size_t>(v)];
  std::string out = val.name + " " + shape_str(val.shape);
  if (val.role != ValueRole::Intermediate) out += std::string(" (") + fb::EnumNameValueRole(val.role) + ")";
  return out;
}

std::string values_str(const GraphDef& g, const std::vector<int>& list) {
  std::string out;
  for (int v : list) out += (out.empty() ? "" : ", ") + value_str(g, v);
  return out.empty() ? "(none)" : out;
}

void print_graph(const char* title, const GraphDef& g, std::ostream& os, const std::vector<int>& loop_invariant = {}) {
  os << "  graph " << title << (g.name.empty() ? "" : " '" + g.name + "'") << ": " << g.values.size() << " values, "
     << g.ops.size() << " ops\n";
  os << "    inputs:  " << values_str(g, g.inputs) << "\n";
  for (size_t i = 0; i < g.ops.size(); ++i) {
    const OpNode& op = g.ops[i];
    const std::string attrs = attrs_str(op.attrs);
    os << "    [" << i << "] " << fb::EnumNameOpKind(op.kind);
    if (!op.name.empty()) os << " '" << op.name << "'";
    if (!attrs.empty()) os << " (" << attrs << ")";
    os << "\n        in:  " << values_str(g, op.inputs) << "\n        out: " << values_str(g, op.outputs) << "\n";
    for (const TensorView* t : op.params) os << "        param " << t->name << " " << shape_str(t->shape) << "\n";
  }
  os << "    outputs: " << values_str(g, g.outputs) << "\n";
  const GraphRewrites rw = plan_rewrites(g, loop_invariant);
  for (const std::string& line : rw.describe(g)) os << "    rewrite at load: " << line << "\n";
}

// ---------------------------------------------------------------- options in words

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// "3.2 s" for 8 steps of 0.4 s.
std::string seconds_str(int steps, float dt) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g s", steps * static_cast<double>(dt));
  return buf;
}

std::string edge_influence_words(EdgeInfluenceCombine c) {
  switch (c) {
    case EdgeInfluenceCombine::Attention:
      return "attention";
    case EdgeInfluenceCombine::BiRnn:
      return "bi-rnn";
    default:
      return lower(edge_influence_combine_name(c));
  }
}

std::string joint_modes_str(const Hyperparameters& h) {
  const uint64_t joint = joint_latent_modes(h);
  return joint == std::numeric_limits<uint64_t>::max() ? "more than 2^64" : std::to_string(joint);
}

// The op reading the first value of `role` in g, or nullptr.
const OpNode* op_reading(const GraphDef& g, ValueRole role) {
  const int v = g.find_input(role);
  if (v < 0) return nullptr;
  for (const OpNode& op : g.ops)
    for (int in : op.inputs)
      if (in == v) return &op;
  return nullptr;
}

// "VEHICLE, PEDESTRIAN predicted", or "VEHICLE predicted (PEDESTRIAN a neighbour only)" for
// environment types some edge type reads but no model predicts ("not used" when none does).
std::string agent_types_words(const Model& m) {
  std::string predicted, neighbours, unused;
  auto is_neighbour = [&](const std::string& type) {
    for (const AgentModel& a : m.graph().agents)
      for (const EdgeTypeDef& e : a.edge_types)
        if (e.src == type || e.dst == type) return true;
    return false;
  };
  for (const AgentModel& a : m.graph().agents) predicted += (predicted.empty() ? "" : ", ") + a.node_type;
  for (const NodeTypeDef& nt : m.environment.node_types) {
    if (m.graph().find_agent(nt.name)) continue;
    std::string& list = is_neighbour(nt.name) ? neighbours : unused;
    list += (list.empty() ? "" : ", ") + nt.name;
  }
  std::string extra;
  if (!neighbours.empty()) extra += neighbours + " a neighbour only";
  if (!unused.empty()) extra += (extra.empty() ? "" : ", ") + unused + " not used";
  return predicted + " predicted" + (extra.empty() ? "" : " (" + extra + ")");
}

// How the encoder computes the p(z|x) logits from x: one Linear ("linear in x"), or
// through a hidden layer (p_z_x_MLP_dims). Read from the graphs, which all agent types share.
std::string p_z_x_words(const Model& m) {
  for (const AgentModel& a : m.graph().agents) {
    const int logits = a.encoder.find_output(ValueRole::LatentLogits);
    for (const OpNode& op : a.encoder.ops) {
      if (op.inputs.empty() || std::find(op.outputs.begin(), op.outputs.end(), logits) == op.outputs.end()) continue;
      const ValueDef& in = a.encoder.values[static_cast<size_t>(op.inputs[0])];
      if (in.role == ValueRole::Condition) return "linear in x";
      const auto* linear = std::get_if<LinearAttrs>(&op.attrs);
      return "MLP, hidden " + (linear ? std::to_string(linear->in_features) : shape_str(in.shape));
    }
  }
  return m.hyperparameters.p_z_x_mlp_dims > 0 ? "MLP, hidden " + std::to_string(m.hyperparameters.p_z_x_mlp_dims)
                                              : "linear in x";
}

// Per agent type conditioning on the robot's plan: how its encoder reads it.
std::string robot_future_words(const Model& m) {
  std::string uses;
  for (const AgentModel& a : m.graph().agents) {
    const OpNode* op = op_reading(a.encoder, ValueRole::RobotFuture);
    if (!op) continue;
    std::string use = "(" + a.node_type + ": ";
    if (const auto* lstm = std::get_if<LstmAttrs>(&op->attrs))
      use += std::string(lstm->bidirectional ? "bidirectional" : "unidirectional") + " LSTM, hidden " +
             std::to_string(lstm->hidden_size);
    else
      use += std::string(fb::EnumNameOpKind(op->kind)) + " '" + op->name + "'";
    if (a.decoder_step.find_input(ValueRole::RobotStep) >= 0) use += ", each step fed to the decoder";
    uses += " " + use + ")";
  }
  if (uses.empty()) return "none";
  const std::string robot = m.environment.robot_type.empty() ? "robot" : m.environment.robot_type + " robot";
  return "the " + robot + "'s next " + std::to_string(m.hyperparameters.prediction_horizon) + " steps" + uses;
}

// "Unicycle (distribution true), limits max_a 4, ..." (the limits are recorded; the original never applies them).
std::string dynamics_words(const DynamicsDef& d) {
  std::ostringstream os;
  os << fb::EnumNameDynamicsKind(d.kind) << " (distribution " << (d.distribution ? "true" : "false") << ")";
  for (size_t i = 0; i < d.limits.size(); ++i)
    os << (i ? ", " : ", limits ") << d.limits[i].name << " " << d.limits[i].value;
  if (!d.limits.empty()) os << " (recorded, never applied)";
  return os.str();
}

std::string dropout_str(float p) {
  std::ostringstream os;
  os << p;
  return os.str();
}

std::string map_encoder_words(const AgentModel& a) {
  if (!a.map_encoder) return "none";
  const MapEncoderDef& me = *a.map_encoder;
  std::string patch = "patch";
  if (const int v = a.encoder.find_input(ValueRole::MapPatch); v >= 0) {
    const std::vector<int>& shape = a.encoder.values[static_cast<size_t>(v)].shape;
    patch = "";
    for (size_t i = 0; i < shape.size(); ++i) patch += (i ? "x" : "") + std::to_string(shape[i]);
    patch += " patch";
  }
  return patch + " around the agent, turned by its heading (state " + std::to_string(me.heading_state_index) + "), " +
         std::to_string(me.hidden_channels.size()) + " convolutions (channels " + list_str(me.hidden_channels) +
         ", kernels " + list_str(me.kernel_sizes) + ", strides " + list_str(me.strides) + ") to " +
         std::to_string(me.output_size) + ", patch_size " + list_str(me.patch_size) + ", dropout " +
         dropout_str(me.dropout) + " in training";
}

void print_options(const std::vector<ModelOption>& options, const char* indent, std::ostream& os) {
  for (const ModelOption& o : options) os << indent << o.name << ": " << o.text << "\n";
}

}  // namespace

uint64_t joint_latent_modes(const Hyperparameters& h) {
  const uint64_t k = static_cast<uint64_t>(std::max(h.latent_k, 0));
  uint64_t joint = 1;
  for (int i = 0; i < h.latent_n; ++i) {
    if (k != 0 && joint > std::numeric_limits<uint64_t>::max() / k) return std::numeric_limits<uint64_t>::max();
    joint *= k;
  }
  return joint;
}

std::vector<ModelOption> describe_model_options(const Model& m) {
  const Hyperparameters& h = m.hyperparameters;
  const float dt = m.environment.dt;
  const std::string no_edges = "none (no edge encoding)";
  std::vector<ModelOption> out;
  out.push_back({"agent types", agent_types_words(m)});
  out.push_back({"latent", "N=" + std::to_string(h.latent_n) + " x K=" + std::to_string(h.latent_k) + " (" +
                               joint_modes_str(h) + " joint modes)"});
  out.push_back({"history", "up to " + std::to_string(h.maximum_history_length) + " steps before t (" +
                                seconds_str(h.maximum_history_length, dt) + "), at least " +
                                std::to_string(h.minimum_history_length)});
  out.push_back(
      {"horizon", std::to_string(h.prediction_horizon) + " steps (" + seconds_str(h.prediction_horizon, dt) + ")"});
  out.push_back({"edge encoding", yes_no(h.edge_encoding)});
  out.push_back(
      {"edge state combine", h.edge_encoding ? lower(edge_state_combine_name(h.edge_state_combine)) : no_edges});
  out.push_back({"edge influence", h.edge_encoding ? edge_influence_words(h.edge_influence_combine) : no_edges});
  out.push_back({"dynamic edges", !h.edge_encoding  ? no_edges
                                  : h.dynamic_edges ? "yes (addition filter " + list_str(h.edge_addition_filter) +
                                                          ", removal filter " + list_str(h.edge_removal_filter) + ")"
                                                    : "no"});
  out.push_back({"p(z|x)", p_z_x_words(m)});
  out.push_back({"decoder", "GRU, hidden " + std::to_string(h.dec_rnn_dim) + ", GMM of " +
                                std::to_string(h.gmm_components) + " component" + (h.gmm_components == 1 ? "" : "s")});
  out.push_back({"robot future", robot_future_words(m)});
  return out;
}

std::vector<ModelOption> describe_agent_options(const AgentModel& a) {
  return {{"dynamics", dynamics_words(a.dynamics)}, {"map encoder", map_encoder_words(a)}};
}

namespace {

void print_environment(const EnvironmentDef& env, std::ostream& os) {
  os << "environment '" << env.name << "': dt " << env.dt << " s, robot type "
     << (env.robot_type.empty() ? "(none)" : env.robot_type) << "\n";
  for (const NodeTypeDef& nt : env.node_types) {
    os << "  node type " << nt.name << "\n"
       << "    state: " << state_str(nt.state) << "\n"
       << "    mean:  " << list_str(nt.mean) << "\n"
       << "    std:   " << list_str(nt.std_dev) << "\n";
  }
  for (const AttentionRadiusDef& r : env.attention_radii) {
    os << "  attention radius " << r.src << "->" << r.dst << ": " << r.radius << "\n";
  }
}

void print_hyperparameters(const Hyperparameters& h, std::ostream& os) {
  os << "hyperparameters\n"
     << "  prediction_horizon:         " << h.prediction_horizon << "\n"
     << "  minimum_history_length:     " << h.minimum_history_length << "\n"
     << "  maximum_history_length:     " << h.maximum_history_length << "\n"
     << "  latent_n x latent_k:        " << h.latent_n << " x " << h.latent_k << "\n"
     << "  gmm_components:             " << h.gmm_components << "\n"
     << "  dec_rnn_dim:                " << h.dec_rnn_dim << "\n"
     << "  enc_rnn_dim_history:        " << h.enc_rnn_dim_history << "\n"
     << "  enc_rnn_dim_edge:           " << h.enc_rnn_dim_edge << "\n"
     << "  enc_rnn_dim_edge_influence: " << h.enc_rnn_dim_edge_influence << "\n"
     << "  enc_rnn_dim_future:         " << h.enc_rnn_dim_future << "\n"
     << "  p_z_x_mlp_dims:             " << h.p_z_x_mlp_dims << "\n"
     << "  edge_encoding:              " << yes_no(h.edge_encoding) << "\n"
     << "  edge_state_combine:         " << edge_state_combine_name(h.edge_state_combine) << "\n"
     << "  edge_influence_combine:     " << edge_influence_combine_name(h.edge_influence_combine) << "\n"
     << "  dynamic_edges:              " << yes_no(h.dynamic_edges) << "\n"
     << "  edge_addition_filter:       " << list_str(h.edge_addition_filter) << "\n"
     << "  edge_removal_filter:        " << list_str(h.edge_removal_filter) << "\n"
     << "  edge_connection_threshold:  " << h.edge_connection_threshold << "\n"
     << "  incl_robot_node:            " << yes_no(h.incl_robot_node) << "\n"
     << "  use_map_encoding:           " << yes_no(h.use_map_encoding) << "\n"
     << "  offline_scene_graph:        " << yes_no(h.offline_scene_graph) << "\n"
     << "  log_p_yt_xz_max:            " << h.log_p_yt_xz_max << "\n";
}

void print_agent(const AgentModel& a, std::ostream& os) {
  os << "agent " << a.node_type << "\n"
     << "  state:      " << state_str(a.state) << "\n"
     << "  pred_state: " << state_str(a.pred_state) << "\n";
  for (size_t i = 0; i < a.edge_types.size(); ++i) {
    const EdgeTypeDef& e = a.edge_types[i];
    os << "  edge type " << i << ": " << e.name << " (" << e.src << "->" << e.dst << "), radius " << e.attention_radius
       << ", neighbor state dim " << e.neighbor_state_dim << "\n";
  }
  print_options(describe_agent_options(a), "  ", os);
  print_graph("encoder", a.encoder, os);
  print_graph("decoder_initial", a.decoder_initial, os);
  print_graph("decoder_step", a.decoder_step, os, decoder_loop_invariants(a.decoder_step));
  if (const Step0Table t = plan_step0_table(a.decoder_initial, a.decoder_step); t.applies)
    os << "    rewrite at load: " << t.describe() << "\n";
  if (a.dynamics.initializer) print_graph("dynamics initializer", *a.dynamics.initializer, os);
}

}  // namespace

void print_model_summary(const Model& m, std::ostream& os) {
  os << "trajrt model: " << m.graph().file().source() << " (" << m.graph().file().size() << " bytes, schema version "
     << m.schema_version << ")\n";

  const Provenance& p = m.provenance;
  os << "provenance\n"
     << "  checkpoint: " << p.checkpoint_file << " sha256 " << p.checkpoint_sha256 << "\n"
     << "  config:     " << p.config_file << " sha256 " << p.config_sha256 << "\n"
     << "  converter:  " << p.converter_version << "\n"
     << "  weights:    "
     << (p.random_init_seed >= 0 ? "random init, seed " + std::to_string(p.random_init_seed) : "trained") << "\n";

  print_environment(m.environment, os);
  print_hyperparameters(m.hyperparameters, os);
  os << "robot state: " << state_str(m.robot_state) << "\n";
  os << "options\n";
  print_options(describe_model_options(m), "  ", os);

  for (const AgentModel& a : m.graph().agents) print_agent(a, os);

  size_t training_tensors = 0;
  for (const TensorView& t : m.graph().tensors) training_tensors += t.training_only ? 1 : 0;
  os << "parameters: " << m.inference_parameter_count() << " used by inference, " << m.total_parameter_count()
     << " in total incl. training-only (" << m.graph().tensors.size() << " tensors, " << training_tensors
     << " training-only)\n";
  const ModelBudget& b = m.budget;
  os << "budget (" << b.agent_type << "): " << b.bytes_per_agent << " value bytes per predicted agent, "
     << b.flops_per_agent << " FLOPs per agent with all " << joint_modes_str(m.hyperparameters) << " modes, "
     << b.flops_per_agent_one_mode << " with one mode\n";
}

// ---------------------------------------------------------------- JSON

namespace {

// ordered_json keeps the keys in the order written (sections as in the text summary).
using json = nlohmann::ordered_json;

json state_json(const std::vector<StateDim>& state) {
  json out = json::array();
  for (const StateDim& d : state) out.push_back({{"quantity", d.quantity}, {"axis", d.axis}});
  return out;
}

json attrs_json(const OpAttrs& attrs) {
  return std::visit(
      Overloaded{
          [](std::monostate) { return json::object(); },
          [](const LinearAttrs& a) {
            return json{{"in_features", a.in_features}, {"out_features", a.out_features}, {"bias", a.bias}};
          },
          [](const LstmAttrs& a) {
            return json{{"input_size", a.input_size},
                        {"hidden_size", a.hidden_size},
                        {"bidirectional", a.bidirectional},
                        {"start", fb::EnumNameLstmStart(a.start)},
                        {"output", fb::EnumNameLstmOutput(a.output)},
                        {"initial_state", a.initial_state}};
          },
          [](const GruCellAttrs& a) {
            return json{{"input_size", a.input_size}, {"hidden_size", a.hidden_size}};
          },
          [](const LeakyReluAttrs& a) {
            return json{{"negative_slope", a.negative_slope}};
          },
          [](const Conv2dAttrs& a) {
            return json{{"in_channels", a.in_channels},
                        {"out_channels", a.out_channels},
                        {"kernel", a.kernel},
                        {"stride", a.stride},
                        {"padding", a.padding}};
          },
          [](const AttentionAttrs& a) {
            return json{{"key_size", a.key_size}, {"query_size", a.query_size}, {"hidden_size", a.hidden_size}};
          },
      },
      attrs);
}

json graph_json(const GraphDef& g, const std::vector<int>& loop_invariant = {}) {
  json values = json::array();
  for (const ValueDef& v : g.values) {
    json jv = {{"name", v.name}, {"shape", v.shape}, {"role", fb::EnumNameValueRole(v.role)}};
    if (v.edge_type >= 0) jv["edge_type"] = v.edge_type;
    values.push_back(std::move(jv));
  }
  json ops = json::array();
  for (const OpNode& op : g.ops) {
    json params = json::array();
    for (const TensorView* t : op.params) params.push_back({{"name", t->name}, {"shape", t->shape}});
    ops.push_back({{"kind", fb::EnumNameOpKind(op.kind)},
                   {"name", op.name},
                   {"inputs", op.inputs},
                   {"outputs", op.outputs},
                   {"params", params},
                   {"attrs", attrs_json(op.attrs)}});
  }
  return {{"name", g.name},     {"values", values},     {"ops", ops},
          {"inputs", g.inputs}, {"outputs", g.outputs}, {"rewrites", plan_rewrites(g, loop_invariant).describe(g)}};
}

// {"latent": "N=1 x K=25 (25 joint modes)", ...}, the option lines of the text summary.
json options_json(const std::vector<ModelOption>& options) {
  json out = json::object();
  for (const ModelOption& o : options) out[o.name] = o.text;
  return out;
}

json environment_json(const EnvironmentDef& env) {
  json node_types = json::array();
  for (const NodeTypeDef& nt : env.node_types) {
    node_types.push_back({{"name", nt.name}, {"state", state_json(nt.state)}, {"mean", nt.mean}, {"std", nt.std_dev}});
  }
  json radii = json::array();
  for (const AttentionRadiusDef& r : env.attention_radii) {
    radii.push_back({{"src", r.src}, {"dst", r.dst}, {"radius", r.radius}});
  }
  return {{"name", env.name},
          {"dt", env.dt},
          {"node_types", node_types},
          {"attention_radii", radii},
          {"robot_type", env.robot_type}};
}

json hyperparameters_json(const Hyperparameters& h) {
  return {
      {"prediction_horizon", h.prediction_horizon},
      {"minimum_history_length", h.minimum_history_length},
      {"maximum_history_length", h.maximum_history_length},
      {"latent_n", h.latent_n},
      {"latent_k", h.latent_k},
      {"gmm_components", h.gmm_components},
      {"dec_rnn_dim", h.dec_rnn_dim},
      {"enc_rnn_dim_history", h.enc_rnn_dim_history},
      {"enc_rnn_dim_edge", h.enc_rnn_dim_edge},
      {"enc_rnn_dim_edge_influence", h.enc_rnn_dim_edge_influence},
      {"enc_rnn_dim_future", h.enc_rnn_dim_future},
      {"p_z_x_mlp_dims", h.p_z_x_mlp_dims},
      {"edge_encoding", h.edge_encoding},
      {"edge_state_combine", edge_state_combine_name(h.edge_state_combine)},
      {"edge_influence_combine", edge_influence_combine_name(h.edge_influence_combine)},
      {"dynamic_edges", h.dynamic_edges},
      {"edge_addition_filter", h.edge_addition_filter},
      {"edge_removal_filter", h.edge_removal_filter},
      {"edge_connection_threshold", h.edge_connection_threshold},
      {"incl_robot_node", h.incl_robot_node},
      {"use_map_encoding", h.use_map_encoding},
      {"offline_scene_graph", h.offline_scene_graph},
      {"log_p_yt_xz_max", h.log_p_yt_xz_max},
  };
}

json agent_json(const AgentModel& a) {
  json edges = json::array();
  for (const EdgeTypeDef& e : a.edge_types) {
    edges.push_back({{"name", e.name},
                     {"src", e.src},
                     {"dst", e.dst},
                     {"attention_radius", e.attention_radius},
                     {"neighbor_state_dim", e.neighbor_state_dim}});
  }
  json limits = json::object();
  for (const DynamicsLimit& l : a.dynamics.limits) limits[l.name] = l.value;
  json dyn = {{"kind", fb::EnumNameDynamicsKind(a.dynamics.kind)},
              {"distribution", a.dynamics.distribution},
              {"limits", limits}};
  if (a.dynamics.initializer) dyn["initializer"] = graph_json(*a.dynamics.initializer);
  json ja = {{"node_type", a.node_type},
             {"state", state_json(a.state)},
             {"pred_state", state_json(a.pred_state)},
             {"edge_types", edges},
             {"encoder", graph_json(a.encoder)},
             {"decoder_initial", graph_json(a.decoder_initial)},
             {"decoder_step", graph_json(a.decoder_step, decoder_loop_invariants(a.decoder_step))},
             {"dynamics", dyn}};
  ja["options"] = options_json(describe_agent_options(a));
  if (a.map_encoder) {
    const MapEncoderDef& me = *a.map_encoder;
    ja["map_encoder"] = {{"map_channels", me.map_channels}, {"hidden_channels", me.hidden_channels},
                         {"kernel_sizes", me.kernel_sizes}, {"strides", me.strides},
                         {"patch_size", me.patch_size},     {"heading_state_index", me.heading_state_index},
                         {"output_size", me.output_size},   {"dropout", me.dropout}};
  }
  return ja;
}

}  // namespace

void print_model_summary_json(const Model& m, std::ostream& os) {
  json j;
  j["file"] = {
      {"source", m.graph().file().source()}, {"bytes", m.graph().file().size()}, {"schema_version", m.schema_version}};
  const Provenance& p = m.provenance;
  j["provenance"] = {{"checkpoint_file", p.checkpoint_file},
                     {"checkpoint_sha256", p.checkpoint_sha256},
                     {"config_file", p.config_file},
                     {"config_sha256", p.config_sha256},
                     {"converter_version", p.converter_version},
                     {"random_init_seed", p.random_init_seed}};

  j["environment"] = environment_json(m.environment);

  const Hyperparameters& h = m.hyperparameters;
  j["hyperparameters"] = hyperparameters_json(h);
  j["robot_state"] = state_json(m.robot_state);
  j["options"] = options_json(describe_model_options(m));
  const uint64_t joint = joint_latent_modes(h);  // null when K^N does not fit 64 bits
  j["joint_latent_modes"] = joint == std::numeric_limits<uint64_t>::max() ? json(nullptr) : json(joint);

  json agents = json::array();
  for (const AgentModel& a : m.graph().agents) agents.push_back(agent_json(a));
  j["agents"] = agents;

  size_t training_tensors = 0;
  for (const TensorView& t : m.graph().tensors) training_tensors += t.training_only ? 1 : 0;
  j["parameters"] = {{"inference", m.inference_parameter_count()},
                     {"total", m.total_parameter_count()},
                     {"tensors", m.graph().tensors.size()},
                     {"training_only_tensors", training_tensors}};
  j["budget"] = {{"agent_type", m.budget.agent_type},
                 {"bytes_per_agent", m.budget.bytes_per_agent},
                 {"flops_per_agent", m.budget.flops_per_agent},
                 {"flops_per_agent_one_mode", m.budget.flops_per_agent_one_mode}};
  os << j.dump(2) << "\n";
}

}  // namespace trajrt
