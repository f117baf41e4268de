#include "trajrt/inspect.h"

#include "trajrt/graph_rewrites.h"

#include <nlohmann/json.hpp>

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
                      << a.kernel[1] << ", stride " << a.stride[0] << "x" << a.stride[1] << ", padding "
                      << a.padding[0] << "x" << a.padding[1];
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

}  // namespace

void print_model_summary(const Model& m, std::ostream& os) {
  os << "trajrt model: " << m.file().source() << " (" << m.file().size() << " bytes, schema version "
     << m.schema_version << ")\n";

  const Provenance& p = m.provenance;
  os << "provenance\n"
     << "  checkpoint: " << p.checkpoint_file << " sha256 " << p.checkpoint_sha256 << "\n"
     << "  config:     " << p.config_file << " sha256 " << p.config_sha256 << "\n"
     << "  converter:  " << p.converter_version << "\n"
     << "  weights:    " << (p.random_init_seed >= 0 ? "random init, seed " + std::to_string(p.random_init_seed) : "trained")
     << "\n";

  const EnvironmentDef& env = m.environment;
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

  const Hyperparameters& h = m.hyperparameters;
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
     << "  edge_state_combine:         " << fb::EnumNameEdgeStateCombine(h.edge_state_combine) << "\n"
     << "  edge_influence_combine:     " << fb::EnumNameEdgeInfluenceCombine(h.edge_influence_combine) << "\n"
     << "  dynamic_edges:              " << yes_no(h.dynamic_edges) << "\n"
     << "  edge_addition_filter:       " << list_str(h.edge_addition_filter) << "\n"
     << "  edge_removal_filter:        " << list_str(h.edge_removal_filter) << "\n"
     << "  edge_connection_threshold:  " << h.edge_connection_threshold << "\n"
     << "  incl_robot_node:            " << yes_no(h.incl_robot_node) << "\n"
     << "  use_map_encoding:           " << yes_no(h.use_map_encoding) << "\n"
     << "  offline_scene_graph:        " << yes_no(h.offline_scene_graph) << "\n"
     << "  log_p_yt_xz_max:            " << h.log_p_yt_xz_max << "\n";
  os << "robot state: " << state_str(m.robot_state) << "\n";

  for (const AgentModel& a : m.agents) {
    os << "agent " << a.node_type << "\n"
       << "  state:      " << state_str(a.state) << "\n"
       << "  pred_state: " << state_str(a.pred_state) << "\n";
    for (size_t i = 0; i < a.edge_types.size(); ++i) {
      const EdgeTypeDef& e = a.edge_types[i];
      os << "  edge type " << i << ": " << e.name << " (" << e.src << "->" << e.dst << "), radius " << e.attention_radius
         << ", neighbor state dim " << e.neighbor_state_dim << "\n";
    }
    os << "  dynamics: " << fb::EnumNameDynamicsKind(a.dynamics.kind) << ", distribution "
       << yes_no(a.dynamics.distribution);
    for (const DynamicsLimit& l : a.dynamics.limits) os << ", " << l.name << " " << l.value;
    os << "\n";
    if (a.map_encoder) {
      const MapEncoderDef& me = *a.map_encoder;
      os << "  map encoder: " << me.map_channels << " channels, hidden channels " << list_str(me.hidden_channels)
         << ", kernels " << list_str(me.kernel_sizes) << ", strides " << list_str(me.strides) << ", patch "
         << list_str(me.patch_size) << ", heading state index " << me.heading_state_index << ", output "
         << me.output_size << ", dropout " << me.dropout << "\n";
    }
    print_graph("encoder", a.encoder, os);
    print_graph("decoder_initial", a.decoder_initial, os);
    print_graph("decoder_step", a.decoder_step, os, decoder_loop_invariants(a.decoder_step));
    if (const Step0Table t = plan_step0_table(a.decoder_initial, a.decoder_step); t.applies)
      os << "    rewrite at load: " << t.describe() << "\n";
    if (a.dynamics.initializer) print_graph("dynamics initializer", *a.dynamics.initializer, os);
  }

  size_t training_tensors = 0;
  for (const TensorView& t : m.tensors) training_tensors += t.training_only ? 1 : 0;
  os << "parameters: " << m.inference_parameter_count() << " used by inference, " << m.total_parameter_count()
     << " in total incl. training-only (" << m.tensors.size() << " tensors, " << training_tensors
     << " training-only)\n";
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
            return json{{"input_size", a.input_size},       {"hidden_size", a.hidden_size},
                        {"bidirectional", a.bidirectional}, {"start", fb::EnumNameLstmStart(a.start)},
                        {"output", fb::EnumNameLstmOutput(a.output)}, {"initial_state", a.initial_state}};
          },
          [](const GruCellAttrs& a) { return json{{"input_size", a.input_size}, {"hidden_size", a.hidden_size}}; },
          [](const LeakyReluAttrs& a) { return json{{"negative_slope", a.negative_slope}}; },
          [](const Conv2dAttrs& a) {
            return json{{"in_channels", a.in_channels}, {"out_channels", a.out_channels}, {"kernel", a.kernel},
                        {"stride", a.stride},           {"padding", a.padding}};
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
    ops.push_back({{"kind", fb::EnumNameOpKind(op.kind)}, {"name", op.name}, {"inputs", op.inputs},
                   {"outputs", op.outputs}, {"params", params}, {"attrs", attrs_json(op.attrs)}});
  }
  return {{"name", g.name}, {"values", values}, {"ops", ops}, {"inputs", g.inputs}, {"outputs", g.outputs},
          {"rewrites", plan_rewrites(g, loop_invariant).describe(g)}};
}

}  // namespace

void print_model_summary_json(const Model& m, std::ostream& os) {
  json j;
  j["file"] = {{"source", m.file().source()}, {"bytes", m.file().size()}, {"schema_version", m.schema_version}};
  const Provenance& p = m.provenance;
  j["provenance"] = {{"checkpoint_file", p.checkpoint_file}, {"checkpoint_sha256", p.checkpoint_sha256},
                     {"config_file", p.config_file},         {"config_sha256", p.config_sha256},
                     {"converter_version", p.converter_version}, {"random_init_seed", p.random_init_seed}};

  json node_types = json::array();
  for (const NodeTypeDef& nt : m.environment.node_types) {
    node_types.push_back({{"name", nt.name}, {"state", state_json(nt.state)}, {"mean", nt.mean}, {"std", nt.std_dev}});
  }
  json radii = json::array();
  for (const AttentionRadiusDef& r : m.environment.attention_radii) {
    radii.push_back({{"src", r.src}, {"dst", r.dst}, {"radius", r.radius}});
  }
  j["environment"] = {{"name", m.environment.name}, {"dt", m.environment.dt}, {"node_types", node_types},
                      {"attention_radii", radii}, {"robot_type", m.environment.robot_type}};

  const Hyperparameters& h = m.hyperparameters;
  j["hyperparameters"] = {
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
      {"edge_state_combine", fb::EnumNameEdgeStateCombine(h.edge_state_combine)},
      {"edge_influence_combine", fb::EnumNameEdgeInfluenceCombine(h.edge_influence_combine)},
      {"dynamic_edges", h.dynamic_edges},
      {"edge_addition_filter", h.edge_addition_filter},
      {"edge_removal_filter", h.edge_removal_filter},
      {"edge_connection_threshold", h.edge_connection_threshold},
      {"incl_robot_node", h.incl_robot_node},
      {"use_map_encoding", h.use_map_encoding},
      {"offline_scene_graph", h.offline_scene_graph},
      {"log_p_yt_xz_max", h.log_p_yt_xz_max},
  };
  j["robot_state"] = state_json(m.robot_state);

  json agents = json::array();
  for (const AgentModel& a : m.agents) {
    json edges = json::array();
    for (const EdgeTypeDef& e : a.edge_types) {
      edges.push_back({{"name", e.name}, {"src", e.src}, {"dst", e.dst}, {"attention_radius", e.attention_radius},
                       {"neighbor_state_dim", e.neighbor_state_dim}});
    }
    json limits = json::object();
    for (const DynamicsLimit& l : a.dynamics.limits) limits[l.name] = l.value;
    json dyn = {{"kind", fb::EnumNameDynamicsKind(a.dynamics.kind)}, {"distribution", a.dynamics.distribution},
                {"limits", limits}};
    if (a.dynamics.initializer) dyn["initializer"] = graph_json(*a.dynamics.initializer);
    json ja = {{"node_type", a.node_type}, {"state", state_json(a.state)}, {"pred_state", state_json(a.pred_state)},
               {"edge_types", edges}, {"encoder", graph_json(a.encoder)}, {"decoder_initial", graph_json(a.decoder_initial)},
               {"decoder_step", graph_json(a.decoder_step, decoder_loop_invariants(a.decoder_step))}, {"dynamics", dyn}};
    if (a.map_encoder) {
      const MapEncoderDef& me = *a.map_encoder;
      ja["map_encoder"] = {{"map_channels", me.map_channels}, {"hidden_channels", me.hidden_channels},
                           {"kernel_sizes", me.kernel_sizes}, {"strides", me.strides}, {"patch_size", me.patch_size},
                           {"heading_state_index", me.heading_state_index}, {"output_size", me.output_size},
                           {"dropout", me.dropout}};
    }
    agents.push_back(std::move(ja));
  }
  j["agents"] = agents;

  size_t training_tensors = 0;
  for (const TensorView& t : m.tensors) training_tensors += t.training_only ? 1 : 0;
  j["parameters"] = {{"inference", m.inference_parameter_count()}, {"total", m.total_parameter_count()},
                     {"tensors", m.tensors.size()}, {"training_only_tensors", training_tensors}};
  os << j.dump(2) << "\n";
}

}  // namespace trajrt
