#include "validate_model.h"
#include "validate_roles.h"

#include <cmath>
#include <cstdint>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "trajrt/model_file.h"
#include "trajrt/model_graph.h"
#include "trajrt/ops/op.h"
#include "trajrt/ops/op_check.h"
#include "trajrt_generated.h"

namespace trajrt {
namespace {

Status corrupt(const std::string& m) { return Status::CorruptModel(m); }

std::string str(const flatbuffers::String* s) { return s ? s->str() : std::string(); }

bool finite(float x) { return std::isfinite(x); }

std::string roles_name(fb::ValueRole r) {
  const char* n = fb::EnumNameValueRole(r);
  return (n && *n) ? n : cat("role#", static_cast<int>(r));
}

// ------------------------------------------------------------ storage

Status validate_buffers(const fb::Model& model, const uint8_t* file_start, size_t file_size) {
  const auto& buffers = *model.buffers();
  for (flatbuffers::uoffset_t i = 0; i < buffers.size(); ++i) {
    const fb::Buffer* b = buffers.Get(i);
    if (!b->data() || b->data()->size() == 0) continue;
    const uint8_t* start = b->data()->Data();
    auto offset = static_cast<size_t>(start - file_start);
    if (offset + b->data()->size() > file_size) {
      return corrupt(cat("buffer ", i, " extends past the end of the file"));
    }
    if (offset % kBufferAlignment != 0) {
      return corrupt(cat("buffer ", i, " data at file offset ", offset, " is not ", kBufferAlignment, "-byte aligned"));
    }
  }
  return Status::Ok();
}

Status validate_tensors(const fb::Model& model) {
  const auto& tensors = *model.tensors();
  const auto& buffers = *model.buffers();
  std::set<std::string> names;
  for (flatbuffers::uoffset_t i = 0; i < tensors.size(); ++i) {
    const fb::Tensor* t = tensors.Get(i);
    const std::string name = t->name()->str();
    const std::string label = cat("tensor ", i, " '", name, "'");
    if (!names.insert(name).second) return corrupt(cat(label, " has the same name as an earlier tensor"));
    if (t->dtype() != fb::DType::Float32) {
      return Status::Unsupported(
          cat(label, " has dtype ", static_cast<int>(t->dtype()), ", only Float32 is supported"));
    }
    if (t->buffer() >= buffers.size()) {
      return corrupt(cat(label, " buffer ", t->buffer(), " out of range (", buffers.size(), " buffers)"));
    }
    const Shape shape = to_shape(t->shape());
    for (int d : shape) {
      if (d < 0) return corrupt(cat(label, " shape ", shape_str(shape), " has a negative dim"));
    }
    const fb::Buffer* b = buffers.Get(t->buffer());
    const uint64_t bytes = b->data() ? b->data()->size() : 0;
    if (static_cast<uint64_t>(numel(shape)) * sizeof(float) != bytes) {
      return corrupt(cat(label, " shape ", shape_str(shape), " does not match its buffer size (buffer ", t->buffer(),
                         " holds ", bytes, " bytes, the shape needs ",
                         static_cast<uint64_t>(numel(shape)) * sizeof(float), ")"));
    }
  }
  return Status::Ok();
}

// ------------------------------------------------------------ environment

Status validate_state(const flatbuffers::Vector<flatbuffers::Offset<fb::StateDim>>& state, const std::string& label) {
  if (state.size() == 0) return corrupt(cat(label, " state layout is empty"));
  return Status::Ok();
}

const fb::NodeType* find_node_type(const fb::Environment& env, const std::string& name) {
  for (const fb::NodeType* nt : *env.node_types()) {
    if (nt->name()->str() == name) return nt;
  }
  return nullptr;
}

Status validate_environment(const fb::Environment& env) {
  if (!finite(env.dt()) || env.dt() <= 0) return corrupt(cat("environment dt ", env.dt(), " must be finite and > 0"));
  if (env.node_types()->size() == 0) return corrupt("environment has no node types");
  std::set<std::string> names;
  for (const fb::NodeType* nt : *env.node_types()) {
    const std::string label = cat("node type '", nt->name()->str(), "'");
    if (!names.insert(nt->name()->str()).second) return corrupt(cat(label, " is listed twice"));
    TRAJRT_RETURN_IF_ERROR(validate_state(*nt->state(), label));
    const auto n = nt->state()->size();
    if (nt->standardization_mean()->size() != n || nt->standardization_std()->size() != n) {
      return corrupt(cat(label, " has ", n, " state dims but ", nt->standardization_mean()->size(), " means and ",
                         nt->standardization_std()->size(), " stds"));
    }
    for (flatbuffers::uoffset_t i = 0; i < n; ++i) {
      const float mean = nt->standardization_mean()->Get(i);
      const float sd = nt->standardization_std()->Get(i);
      if (!finite(mean)) return corrupt(cat(label, " standardization mean ", i, " is not finite"));
      if (!finite(sd) || sd <= 0)
        return corrupt(cat(label, " standardization std ", i, " = ", sd, " must be finite and > 0"));
    }
  }
  for (const fb::AttentionRadius* r : *env.attention_radii()) {
    const std::string label = cat("attention radius ", r->src()->str(), "->", r->dst()->str());
    if (!find_node_type(env, r->src()->str()) || !find_node_type(env, r->dst()->str())) {
      return corrupt(cat(label, " names an unknown node type"));
    }
    if (!finite(r->radius()) || r->radius() <= 0)
      return corrupt(cat(label, " = ", r->radius(), " must be finite and > 0"));
  }
  if (env.robot_type() && env.robot_type()->size() > 0 && !find_node_type(env, env.robot_type()->str())) {
    return corrupt(cat("environment robot_type '", env.robot_type()->str(), "' is not a node type"));
  }
  return Status::Ok();
}

// ------------------------------------------------------------ hyperparameters

Status in_range(const char* field, int64_t v, int64_t lo, int64_t hi) {
  if (v < lo || v > hi) return corrupt(cat("hyperparameter ", field, " = ", v, " is outside [", lo, ", ", hi, "]"));
  return Status::Ok();
}

Status validate_filter(const char* field, const flatbuffers::Vector<float>& f) {
  if (f.size() == 0) return corrupt(cat("hyperparameter ", field, " is empty"));
  for (float x : f) {
    if (!finite(x)) return corrupt(cat("hyperparameter ", field, " has a non-finite entry"));
  }
  return Status::Ok();
}

Status no_reference(const std::string& option, const char* why) {
  return Status::Unsupported(cat("model declares ", option,
                                 ", which the original Trajectron++ code cannot run at inference (", why,
                                 "): there is no reference to match"));
}

// The option values on which the original fails at inference (GOLDEN_FORMAT_CONFIG.md); the
// edge options count only with edge encoding, the only place the original reads them.
Status refuse_unrunnable_options(const fb::Hyperparameters& h) {
  if (h.gmm_components() != 1) {
    return no_reference(cat("gmm_components = ", h.gmm_components()), "GMM2D.mode() fails on more than one component");
  }
  if (!h.edge_encoding()) return Status::Ok();
  using C = fb::EdgeInfluenceCombine;
  if (h.edge_influence_combine() != C::Attention && h.edge_influence_combine() != C::BiRnn) {
    return no_reference(cat("edge_influence_combine ", fb::EnumNameEdgeInfluenceCombine(h.edge_influence_combine())),
                        "only bi-rnn and attention set its output size");
  }
  if (h.edge_state_combine() == fb::EdgeStateCombine::Max) {
    return no_reference("edge_state_combine Max", "torch.stack of torch.max's (values, indices)");
  }
  if (!h.dynamic_edges())
    return no_reference("dynamic_edges false", "the edge values stay empty and are indexed by edge type");
  if (h.edge_influence_combine() == C::Attention && h.enc_rnn_dim_edge() != h.enc_rnn_dim_edge_influence()) {
    return no_reference(cat("attention with enc_rnn_dim_edge = ", h.enc_rnn_dim_edge(),
                            " != enc_rnn_dim_edge_influence = ", h.enc_rnn_dim_edge_influence()),
                        "AdditiveAttention is built for enc_rnn_dim_edge_influence inputs");
  }
  return Status::Ok();
}

Status validate_hyperparameters(const fb::Hyperparameters& h) {
  TRAJRT_RETURN_IF_ERROR(in_range("prediction_horizon", h.prediction_horizon(), 1, 100));
  TRAJRT_RETURN_IF_ERROR(in_range("maximum_history_length", h.maximum_history_length(), 0, 100));
  TRAJRT_RETURN_IF_ERROR(in_range("minimum_history_length", h.minimum_history_length(), 0, h.maximum_history_length()));
  TRAJRT_RETURN_IF_ERROR(in_range("latent_n", h.latent_n(), 1, 1024));
  TRAJRT_RETURN_IF_ERROR(in_range("latent_k", h.latent_k(), 1, 1024));
  TRAJRT_RETURN_IF_ERROR(in_range("latent_n*latent_k", int64_t{h.latent_n()} * h.latent_k(), 1, 1024));
  if (joint_latent_modes(h.latent_n(), h.latent_k()) < 0)
    return corrupt(cat("hyperparameters latent_k^latent_n = ", h.latent_k(), "^", h.latent_n(),
                       " joint latent modes exceed ", kMaxJointModes));
  TRAJRT_RETURN_IF_ERROR(in_range("gmm_components", h.gmm_components(), 1, 1 << 16));
  TRAJRT_RETURN_IF_ERROR(in_range("dec_rnn_dim", h.dec_rnn_dim(), 1, 1 << 16));
  TRAJRT_RETURN_IF_ERROR(in_range("enc_rnn_dim_history", h.enc_rnn_dim_history(), 1, 1 << 16));
  TRAJRT_RETURN_IF_ERROR(in_range("enc_rnn_dim_edge", h.enc_rnn_dim_edge(), 0, 1 << 16));
  TRAJRT_RETURN_IF_ERROR(in_range("enc_rnn_dim_edge_influence", h.enc_rnn_dim_edge_influence(), 0, 1 << 16));
  TRAJRT_RETURN_IF_ERROR(in_range("enc_rnn_dim_future", h.enc_rnn_dim_future(), 0, 1 << 16));
  TRAJRT_RETURN_IF_ERROR(in_range("p_z_x_mlp_dims", h.p_z_x_mlp_dims(), 0, 1 << 16));
  if (h.edge_state_combine() > fb::EdgeStateCombine::MAX) {
    return Status::Unsupported(cat("unknown edge_state_combine ", static_cast<int>(h.edge_state_combine())));
  }
  if (h.edge_influence_combine() > fb::EdgeInfluenceCombine::MAX) {
    return Status::Unsupported(cat("unknown edge_influence_combine ", static_cast<int>(h.edge_influence_combine())));
  }
  TRAJRT_RETURN_IF_ERROR(refuse_unrunnable_options(h));
  TRAJRT_RETURN_IF_ERROR(validate_filter("edge_addition_filter", *h.edge_addition_filter()));
  TRAJRT_RETURN_IF_ERROR(validate_filter("edge_removal_filter", *h.edge_removal_filter()));
  if (!finite(h.edge_connection_threshold()) || h.edge_connection_threshold() < 0) {
    return corrupt(
        cat("hyperparameter edge_connection_threshold = ", h.edge_connection_threshold(), " must be finite and >= 0"));
  }
  if (!finite(h.log_p_yt_xz_max())) return corrupt("hyperparameter log_p_yt_xz_max is not finite");
  return Status::Ok();
}

// ------------------------------------------------------------ graphs

// What a graph must provide, beyond being well formed.
struct GraphRequirements {
  std::vector<fb::ValueRole> inputs;
  std::vector<fb::ValueRole> outputs;
};

class GraphValidator {
 public:
  GraphValidator(const fb::Model& model, const fb::AgentGraph& agent, std::string label)
      : model_(model), agent_(agent), label_(std::move(label)) {}

  Status run(const fb::Graph& g, const GraphRequirements& req);
  // Shape of the graph input/output with `role` (first one), or nullptr.
  const Shape* input_shape(fb::ValueRole role) const { return find_role(inputs_, role); }
  const Shape* output_shape(fb::ValueRole role) const { return find_role(outputs_, role); }
  bool reads(fb::ValueRole role) const { return input_shape(role) != nullptr; }

 private:
  Status check_values(const fb::Graph& g);
  Status check_op(const fb::Op& op, int index);
  std::string value_desc(int v) const {
    return cat("'", names_[static_cast<size_t>(v)], "' ", shape_str(shapes_[static_cast<size_t>(v)]));
  }
  std::string op_label(const fb::Op& op) const {
    return cat(fb::EnumNameOpKind(op.kind()), " op '", str(op.name()), "'");
  }
  Status op_error(const fb::Op& op, const std::string& what) const {
    return corrupt(cat(label_, ": ", op_label(op), " ", what));
  }
  const Shape* find_role(const std::vector<int>& list, fb::ValueRole role) const {
    for (int v : list) {
      if (roles_[static_cast<size_t>(v)] == role) return &shapes_[static_cast<size_t>(v)];
    }
    return nullptr;
  }

  const fb::Model& model_;
  const fb::AgentGraph& agent_;
  std::string label_;
  std::vector<Shape> shapes_;
  std::vector<std::string> names_;
  std::vector<fb::ValueRole> roles_;
  std::vector<char> available_;
  std::vector<int> inputs_, outputs_;
};

// Every value's shape is static: the executor sizes each value's buffer from it, so a
// dynamic dim (-1) would get no bytes while its ops still write what their attrs say.
Status GraphValidator::check_values(const fb::Graph& g) {
  for (const fb::Value* v : *g.values()) {
    const Shape shape = to_shape(v->shape());
    const std::string vlabel = cat(label_, ": value '", v->name()->str(), "'");
    for (int d : shape) {
      if (d == -1)
        return corrupt(cat(vlabel, " shape ", shape_str(shape),
                           " has a dynamic dim (-1): every value size must be fixed in the file"));
      if (d < 0) return corrupt(cat(vlabel, " shape ", shape_str(shape), " has a negative dim"));
    }
    if (v->role() > fb::ValueRole::MAX) {
      return Status::Unsupported(cat(vlabel, " has unknown role ", static_cast<int>(v->role())));
    }
    if (v->role() == fb::ValueRole::EdgeNeighbors &&
        (v->edge_type() < 0 || v->edge_type() >= static_cast<int>(agent_.edge_types()->size()))) {
      return corrupt(cat(vlabel, " (EdgeNeighbors) edge_type ", v->edge_type(), " out of range (",
                         agent_.edge_types()->size(), " edge types)"));
    }
    shapes_.push_back(shape);
    names_.push_back(v->name()->str());
    roles_.push_back(v->role());
  }
  return Status::Ok();
}

Status GraphValidator::run(const fb::Graph& g, const GraphRequirements& req) {
  const auto n_values = static_cast<int>(g.values()->size());
  TRAJRT_RETURN_IF_ERROR(check_values(g));
  available_.assign(static_cast<size_t>(n_values), 0);

  for (flatbuffers::uoffset_t i = 0; i < g.inputs()->size(); ++i) {
    const int v = g.inputs()->Get(i);
    if (v < 0 || v >= n_values)
      return corrupt(cat(label_, ": graph input ", i, " refers to value ", v, " out of range (", n_values, " values)"));
    if (available_[static_cast<size_t>(v)])
      return corrupt(cat(label_, ": graph input ", i, " repeats value ", value_desc(v)));
    available_[static_cast<size_t>(v)] = 1;
    inputs_.push_back(v);
  }
  for (flatbuffers::uoffset_t i = 0; i < g.ops()->size(); ++i) {
    TRAJRT_RETURN_IF_ERROR(check_op(*g.ops()->Get(i), static_cast<int>(i)));
  }
  for (flatbuffers::uoffset_t i = 0; i < g.outputs()->size(); ++i) {
    const int v = g.outputs()->Get(i);
    if (v < 0 || v >= n_values)
      return corrupt(
          cat(label_, ": graph output ", i, " refers to value ", v, " out of range (", n_values, " values)"));
    if (!available_[static_cast<size_t>(v)])
      return corrupt(cat(label_, ": graph output ", i, " value ", value_desc(v), " is never produced"));
    outputs_.push_back(v);
  }
  for (fb::ValueRole role : req.inputs) {
    if (!input_shape(role)) return corrupt(cat(label_, ": has no graph input with role ", roles_name(role)));
  }
  for (fb::ValueRole role : req.outputs) {
    if (!output_shape(role)) return corrupt(cat(label_, ": has no graph output with role ", roles_name(role)));
  }
  return Status::Ok();
}

Status GraphValidator::check_op(const fb::Op& op, int index) {
  if (op.kind() > fb::OpKind::MAX) {
    return Status::Unsupported(
        cat(label_, ": op ", index, " '", str(op.name()), "' has unknown kind ", static_cast<int>(op.kind())));
  }
  const auto n_values = static_cast<int>(shapes_.size());
  for (flatbuffers::uoffset_t i = 0; i < op.inputs()->size(); ++i) {
    const int v = op.inputs()->Get(i);
    if (v < 0 || v >= n_values)
      return op_error(op, cat("input ", i, " refers to value ", v, " out of range (", n_values, " values)"));
    if (!available_[static_cast<size_t>(v)]) {
      return op_error(op,
                      cat("input ", i, " refers to value ", v, " ", value_desc(v), " that is not produced before it"));
    }
  }
  for (flatbuffers::uoffset_t i = 0; i < op.outputs()->size(); ++i) {
    const int v = op.outputs()->Get(i);
    if (v < 0 || v >= n_values)
      return op_error(op, cat("output ", i, " refers to value ", v, " out of range (", n_values, " values)"));
    if (available_[static_cast<size_t>(v)]) {
      return op_error(op, cat("output ", i, " writes value ", v, " ", value_desc(v), " that already has a producer"));
    }
  }
  const auto n_tensors = model_.tensors()->size();
  if (op.params()) {
    for (flatbuffers::uoffset_t i = 0; i < op.params()->size(); ++i) {
      const uint32_t t = op.params()->Get(i);
      if (t >= n_tensors)
        return op_error(op, cat("param ", i, " refers to tensor ", t, " out of range (", n_tensors, " tensors)"));
      if (model_.tensors()->Get(t)->training_only()) {
        return op_error(
            op, cat("param ", i, " refers to training-only tensor '", model_.tensors()->Get(t)->name()->str(), "'"));
      }
    }
  }
  if (op.attrs_type() > fb::OpAttrs::MAX) {
    return Status::Unsupported(
        cat(label_, ": ", op_label(op), " has unknown attrs type ", static_cast<int>(op.attrs_type())));
  }
  // The kind's own rules: ops/src/<kind>_op.cpp.
  TRAJRT_RETURN_IF_ERROR(op_registration(op.kind())->check(OpCheck(op, model_, shapes_, names_, label_)));
  for (int v : *op.outputs()) available_[static_cast<size_t>(v)] = 1;
  return Status::Ok();
}

// ------------------------------------------------------------ agents

Status expect_numel(const std::string& label, const Shape* shape, const char* role, int64_t expected) {
  if (!shape) return Status::Ok();
  const int64_t n = numel(*shape);
  if (n != -1 && n != expected) {
    return corrupt(cat(label, ": ", role, " ", shape_str(*shape), " does not have ", expected, " elements"));
  }
  return Status::Ok();
}

// As expect_numel, and the shape must be static (no dynamic dim).
Status expect_static_numel(const std::string& label, const Shape* shape, const char* role, int64_t expected) {
  if (shape && numel(*shape) == -1)
    return corrupt(cat(label, ": ", role, " ", shape_str(*shape), " has a dynamic dim"));
  return expect_numel(label, shape, role, expected);
}

Status validate_map_encoder(const fb::MapEncoderSpec& m, const std::string& label) {
  const size_t layers = m.hidden_channels()->size();
  if (m.map_channels() <= 0 || m.output_size() <= 0)
    return corrupt(cat(label, ": map encoder has non-positive channels or output size"));
  if (layers == 0 || m.kernel_sizes()->size() != layers || m.strides()->size() != layers) {
    return corrupt(
        cat(label, ": map encoder hidden_channels, kernel_sizes and strides must be non-empty and equally long"));
  }
  for (flatbuffers::uoffset_t i = 0; i < layers; ++i) {
    if (m.hidden_channels()->Get(i) <= 0 || m.kernel_sizes()->Get(i) <= 0 || m.strides()->Get(i) <= 0) {
      return corrupt(cat(label, ": map encoder layer ", i, " has a non-positive size"));
    }
  }
  if (m.patch_size()->size() != 4)
    return corrupt(cat(label, ": map encoder patch_size has ", m.patch_size()->size(), " entries, expected 4"));
  if (!finite(m.dropout())) return corrupt(cat(label, ": map encoder dropout is not finite"));
  return Status::Ok();
}

bool same_state(const flatbuffers::Vector<flatbuffers::Offset<fb::StateDim>>& a,
                const flatbuffers::Vector<flatbuffers::Offset<fb::StateDim>>& b) {
  if (a.size() != b.size()) return false;
  for (flatbuffers::uoffset_t i = 0; i < a.size(); ++i) {
    if (a.Get(i)->quantity()->str() != b.Get(i)->quantity()->str() ||
        a.Get(i)->axis()->str() != b.Get(i)->axis()->str())
      return false;
  }
  return true;
}

Status validate_edge_types(const fb::Environment& env, const fb::AgentGraph& agent, const std::string& label) {
  for (const fb::EdgeType* e : *agent.edge_types()) {
    const std::string elabel = cat(label, " edge type '", e->name()->str(), "'");
    if (!find_node_type(env, e->src()->str()) || !find_node_type(env, e->dst()->str())) {
      return corrupt(cat(elabel, " references an unknown node type (", e->src()->str(), "->", e->dst()->str(), ")"));
    }
    if (!finite(e->attention_radius()) || e->attention_radius() <= 0)
      return corrupt(cat(elabel, " attention radius must be finite and > 0"));
    if (e->neighbor_state_dim() <= 0) return corrupt(cat(elabel, " neighbor_state_dim must be > 0"));
  }
  return Status::Ok();
}

// The decoder's GMM outputs and latent inputs have the sizes the hyperparameters and the
// predicted state fix, and what the step graph carries has one size on both sides.
Status validate_decoder_sizes(const fb::Model& model, const fb::AgentGraph& agent, const std::string& label,
                              const GraphValidator& initial, const GraphValidator& step) {
  using R = fb::ValueRole;
  const fb::Hyperparameters& hp = *model.hyperparameters();
  const int64_t latent = int64_t{hp.latent_n()} * hp.latent_k();
  const int64_t m = hp.gmm_components();
  const int64_t p = agent.pred_state()->size();
  const std::string step_label = label + " decoder_step", initial_label = label + " decoder_initial";
  TRAJRT_RETURN_IF_ERROR(expect_numel(step_label, step.output_shape(R::GmmLogPis), "GmmLogPis", m));
  TRAJRT_RETURN_IF_ERROR(expect_numel(step_label, step.output_shape(R::GmmMus), "GmmMus", m * p));
  TRAJRT_RETURN_IF_ERROR(expect_numel(step_label, step.output_shape(R::GmmLogSigmas), "GmmLogSigmas", m * p));
  TRAJRT_RETURN_IF_ERROR(expect_numel(step_label, step.output_shape(R::GmmCorrs), "GmmCorrs", m));
  TRAJRT_RETURN_IF_ERROR(expect_numel(step_label, step.input_shape(R::LatentSample), "LatentSample", latent));
  TRAJRT_RETURN_IF_ERROR(expect_numel(initial_label, initial.input_shape(R::LatentSample), "LatentSample", latent));
  // The step's z is the initial graph's, copied row by row (DecoderRollout): a step that
  // reads z needs an initial graph that reads it (found by fuzz_model_mutate).
  if (step.input_shape(R::LatentSample) && !initial.input_shape(R::LatentSample))
    return corrupt(cat(step_label, " reads a LatentSample input that ", initial_label, " does not have"));
  // The step body is a loop: what it carries must have the same size on both sides.
  const int64_t hidden = numel(*step.input_shape(R::DecoderHidden));
  if (hidden >= 0) {
    TRAJRT_RETURN_IF_ERROR(
        expect_numel(step_label, step.output_shape(R::DecoderHidden), "output DecoderHidden", hidden));
    TRAJRT_RETURN_IF_ERROR(
        expect_numel(initial_label, initial.output_shape(R::DecoderHidden), "DecoderHidden", hidden));
  }
  const int64_t action = numel(*step.input_shape(R::DecoderAction));
  if (action >= 0) {
    TRAJRT_RETURN_IF_ERROR(
        expect_numel(initial_label, initial.output_shape(R::DecoderAction), "DecoderAction", action));
  }
  return Status::Ok();
}

// The dynamics kind and limits, and the Unicycle rule, checked here only (the predictors
// rely on it): its heading correction reads [x, heading], the condition x and one heading,
// and writes one value.
Status validate_dynamics(const fb::Model& model, const fb::AgentGraph& agent, const std::string& label,
                         const GraphValidator& encoder) {
  using R = fb::ValueRole;
  const fb::Dynamics& dyn = *agent.dynamics();
  if (dyn.kind() > fb::DynamicsKind::MAX)
    return Status::Unsupported(cat(label, " has unknown dynamics kind ", static_cast<int>(dyn.kind())));
  if (dyn.limits()) {
    for (const fb::DynamicsLimit* l : *dyn.limits()) {
      if (!finite(l->value())) return corrupt(cat(label, " dynamics limit '", l->name()->str(), "' is not finite"));
    }
  }
  if (dyn.kind() == fb::DynamicsKind::Unicycle && !dyn.initializer()) {
    return corrupt(cat(label, " has Unicycle dynamics without an initializer graph"));
  }
  if (!dyn.initializer()) return Status::Ok();
  const bool unicycle = dyn.kind() == fb::DynamicsKind::Unicycle;
  const std::string init_label = label + " dynamics initializer";
  GraphValidator init(model, agent, init_label);
  GraphRequirements req{{}, {R::HeadingCorrection}};
  if (unicycle) req.inputs = {R::Condition, R::VelocityHeading};
  TRAJRT_RETURN_IF_ERROR(init.run(*dyn.initializer(), req));
  TRAJRT_RETURN_IF_ERROR(expect_numel(init_label, init.output_shape(R::HeadingCorrection), "HeadingCorrection", 1));
  if (unicycle) {
    TRAJRT_RETURN_IF_ERROR(
        expect_static_numel(init_label, init.output_shape(R::HeadingCorrection), "HeadingCorrection", 1));
    TRAJRT_RETURN_IF_ERROR(expect_static_numel(init_label, init.input_shape(R::VelocityHeading), "VelocityHeading", 1));
    const int64_t x = numel(*encoder.output_shape(R::Condition));
    TRAJRT_RETURN_IF_ERROR(expect_static_numel(init_label, init.input_shape(R::Condition), "Condition", x));
  }
  return Status::Ok();
}

// The robot inputs: the encoder reads the robot's present and future together, the
// decoder's robot rows come from that future, and the robot is described (robot_state, and
// an environment robot_type whose layout validate_roles sizes these inputs by).
Status validate_robot_reads(const fb::Model& model, const std::string& label, const GraphValidator& encoder,
                            const GraphValidator& step) {
  using R = fb::ValueRole;
  if (encoder.reads(R::RobotPresent) != encoder.reads(R::RobotFuture))
    return corrupt(cat(label, " encoder reads ", encoder.reads(R::RobotPresent) ? "RobotPresent" : "RobotFuture",
                       " without ", encoder.reads(R::RobotPresent) ? "RobotFuture" : "RobotPresent",
                       "; the robot future conditions through both"));
  if (step.reads(R::RobotStep) && !encoder.reads(R::RobotFuture))
    return corrupt(cat(label, " decoder_step reads RobotStep but the encoder reads no RobotFuture to take it from"));
  if (!encoder.reads(R::RobotFuture)) return Status::Ok();
  if (!model.robot_state() || model.robot_state()->size() == 0)
    return corrupt(cat(label, " reads the robot but the model has no robot_state"));
  const flatbuffers::String* robot_type = model.environment()->robot_type();
  if (!robot_type || robot_type->size() == 0)
    return corrupt(cat(label, " reads the robot but the environment names no robot_type"));
  return Status::Ok();
}

Status validate_agent(const fb::Model& model, const fb::AgentGraph& agent) {
  using R = fb::ValueRole;
  const fb::Environment& env = *model.environment();
  const std::string type = agent.node_type()->str();
  const std::string label = cat("agent '", type, "'");
  const fb::NodeType* nt = find_node_type(env, type);
  if (!nt) return corrupt(cat(label, " is not an environment node type"));
  if (!same_state(*agent.state(), *nt->state()))
    return corrupt(cat(label, " state layout differs from its environment node type"));
  TRAJRT_RETURN_IF_ERROR(validate_state(*agent.pred_state(), label + " pred_state"));
  TRAJRT_RETURN_IF_ERROR(validate_edge_types(env, agent, label));

  const fb::Hyperparameters& hp = *model.hyperparameters();
  const int64_t latent = int64_t{hp.latent_n()} * hp.latent_k();
  GraphValidator encoder(model, agent, label + " encoder");
  TRAJRT_RETURN_IF_ERROR(encoder.run(*agent.encoder(), {{R::NodeHistory}, {R::Condition, R::LatentLogits}}));
  TRAJRT_RETURN_IF_ERROR(
      expect_numel(label + " encoder", encoder.output_shape(R::LatentLogits), "LatentLogits", latent));
  if (encoder.reads(R::MapPatch) && !agent.map_encoder())
    return corrupt(cat(label, " encoder reads a MapPatch but has no map_encoder spec"));
  if (agent.map_encoder()) TRAJRT_RETURN_IF_ERROR(validate_map_encoder(*agent.map_encoder(), label));

  GraphValidator initial(model, agent, label + " decoder_initial");
  TRAJRT_RETURN_IF_ERROR(initial.run(*agent.decoder_initial(),
                                     {{R::Condition, R::NodeCurrentState}, {R::DecoderHidden, R::DecoderAction}}));
  GraphValidator step(model, agent, label + " decoder_step");
  TRAJRT_RETURN_IF_ERROR(
      step.run(*agent.decoder_step(), {{R::DecoderAction, R::DecoderHidden},
                                       {R::DecoderHidden, R::GmmLogPis, R::GmmMus, R::GmmLogSigmas, R::GmmCorrs}}));
  TRAJRT_RETURN_IF_ERROR(validate_decoder_sizes(model, agent, label, initial, step));
  TRAJRT_RETURN_IF_ERROR(validate_dynamics(model, agent, label, encoder));
  return validate_robot_reads(model, label, encoder, step);
}

}  // namespace

Status validate_model(const fb::Model& model, const uint8_t* file_start, size_t file_size) {
  TRAJRT_RETURN_IF_ERROR(validate_buffers(model, file_start, file_size));
  TRAJRT_RETURN_IF_ERROR(validate_tensors(model));
  TRAJRT_RETURN_IF_ERROR(validate_environment(*model.environment()));
  TRAJRT_RETURN_IF_ERROR(validate_hyperparameters(*model.hyperparameters()));
  if (model.agents()->size() == 0) return corrupt("model has no agent graphs");
  TRAJRT_RETURN_IF_ERROR(validate_roles(model));
  std::set<std::string> types;
  for (const fb::AgentGraph* agent : *model.agents()) {
    if (!types.insert(agent->node_type()->str()).second) {
      return corrupt(cat("agent '", agent->node_type()->str(), "' has two agent graphs"));
    }
    TRAJRT_RETURN_IF_ERROR(validate_agent(model, *agent));
  }
  return Status::Ok();
}

}  // namespace trajrt
