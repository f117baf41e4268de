#include "validate_model.h"

#include <cmath>
#include <cstdint>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "trajrt/model_graph.h"
#include "trajrt/model_file.h"
#include "trajrt_generated.h"

namespace trajrt {
namespace {

using Shape = std::vector<int>;
constexpr int kDynamicDim = -1;  // a value dim unknown until run time (e.g. a sequence length)
// Upper bound for sizes in op attrs: far above any Trajectron++ layer, low
// enough that products like 4*hidden_size cannot overflow an int.
constexpr int kMaxAttrSize = 1 << 16;

bool size_ok(int v, int lo = 1) { return v >= lo && v <= kMaxAttrSize; }

template <typename... Args>
std::string cat(const Args&... args) {
  std::ostringstream os;
  (os << ... << args);
  return os.str();
}

Status corrupt(const std::string& m) { return Status::CorruptModel(m); }

std::string str(const flatbuffers::String* s) { return s ? s->str() : std::string(); }

Shape to_shape(const flatbuffers::Vector<int32_t>* v) {
  Shape s;
  if (v) s.assign(v->begin(), v->end());
  return s;
}

std::string shape_str(const Shape& s) {
  std::string out = "[";
  for (size_t i = 0; i < s.size(); ++i) out += (i ? "," : "") + std::to_string(s[i]);
  return out + "]";
}

// Element count, or -1 when a dim is dynamic.
int64_t numel(const Shape& s) {
  int64_t n = 1;
  for (int d : s) {
    if (d < 0) return -1;
    n *= d;
    if (n > (int64_t{1} << 40)) return int64_t{1} << 40;  // saturate: no real tensor is this big
  }
  return n;
}

bool dim_ok(int actual, int expected) { return actual == kDynamicDim || actual == expected; }

bool shapes_compatible(const Shape& a, const Shape& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i] != b[i] && a[i] != kDynamicDim && b[i] != kDynamicDim) return false;
  }
  return true;
}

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
      return corrupt(cat("buffer ", i, " data at file offset ", offset, " is not ", kBufferAlignment,
                         "-byte aligned"));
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
      return Status::Unsupported(cat(label, " has dtype ", static_cast<int>(t->dtype()), ", only Float32 is supported"));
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
      return corrupt(cat(label, " shape ", shape_str(shape), " does not match its buffer size (buffer ",
                         t->buffer(), " holds ", bytes, " bytes, the shape needs ",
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
      if (!finite(sd) || sd <= 0) return corrupt(cat(label, " standardization std ", i, " = ", sd, " must be finite and > 0"));
    }
  }
  for (const fb::AttentionRadius* r : *env.attention_radii()) {
    const std::string label = cat("attention radius ", r->src()->str(), "->", r->dst()->str());
    if (!find_node_type(env, r->src()->str()) || !find_node_type(env, r->dst()->str())) {
      return corrupt(cat(label, " names an unknown node type"));
    }
    if (!finite(r->radius()) || r->radius() <= 0) return corrupt(cat(label, " = ", r->radius(), " must be finite and > 0"));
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
  return Status::Unsupported(cat("model declares ", option, ", which the original Trajectron++ code cannot run at inference (",
                                 why, "): there is no reference to match"));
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
  if (!h.dynamic_edges()) return no_reference("dynamic_edges false", "the edge values stay empty and are indexed by edge type");
  if (h.edge_influence_combine() == C::Attention && h.enc_rnn_dim_edge() != h.enc_rnn_dim_edge_influence()) {
    return no_reference(cat("attention with enc_rnn_dim_edge = ", h.enc_rnn_dim_edge(), " != enc_rnn_dim_edge_influence = ",
                            h.enc_rnn_dim_edge_influence()),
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
    return corrupt(cat("hyperparameter edge_connection_threshold = ", h.edge_connection_threshold(), " must be finite and >= 0"));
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
  Status check_op(const fb::Op& op, int index);
  Status check_op_semantics(const fb::Op& op);
  Status expect_params(const fb::Op& op, size_t n);
  Status expect_io(const fb::Op& op, size_t n_in_min, size_t n_in_max, size_t n_out);
  Status expect_param_shape(const fb::Op& op, size_t i, const char* what, const Shape& expected);
  const Shape& in(const fb::Op& op, size_t i) const { return shapes_[static_cast<size_t>(op.inputs()->Get(i))]; }
  const Shape& out(const fb::Op& op, size_t i) const { return shapes_[static_cast<size_t>(op.outputs()->Get(i))]; }
  std::string value_desc(int v) const { return cat("'", names_[static_cast<size_t>(v)], "' ", shape_str(shapes_[static_cast<size_t>(v)])); }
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

Status GraphValidator::run(const fb::Graph& g, const GraphRequirements& req) {
  const auto n_values = static_cast<int>(g.values()->size());
  for (const fb::Value* v : *g.values()) {
    const Shape shape = to_shape(v->shape());
    const std::string vlabel = cat(label_, ": value '", v->name()->str(), "'");
    for (int d : shape) {
      if (d < kDynamicDim) return corrupt(cat(vlabel, " shape ", shape_str(shape), " has a negative dim"));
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
  available_.assign(static_cast<size_t>(n_values), 0);

  for (flatbuffers::uoffset_t i = 0; i < g.inputs()->size(); ++i) {
    const int v = g.inputs()->Get(i);
    if (v < 0 || v >= n_values) return corrupt(cat(label_, ": graph input ", i, " refers to value ", v, " out of range (", n_values, " values)"));
    if (available_[static_cast<size_t>(v)]) return corrupt(cat(label_, ": graph input ", i, " repeats value ", value_desc(v)));
    available_[static_cast<size_t>(v)] = 1;
    inputs_.push_back(v);
  }
  for (flatbuffers::uoffset_t i = 0; i < g.ops()->size(); ++i) {
    TRAJRT_RETURN_IF_ERROR(check_op(*g.ops()->Get(i), static_cast<int>(i)));
  }
  for (flatbuffers::uoffset_t i = 0; i < g.outputs()->size(); ++i) {
    const int v = g.outputs()->Get(i);
    if (v < 0 || v >= n_values) return corrupt(cat(label_, ": graph output ", i, " refers to value ", v, " out of range (", n_values, " values)"));
    if (!available_[static_cast<size_t>(v)]) return corrupt(cat(label_, ": graph output ", i, " value ", value_desc(v), " is never produced"));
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
    return Status::Unsupported(cat(label_, ": op ", index, " '", str(op.name()), "' has unknown kind ", static_cast<int>(op.kind())));
  }
  const auto n_values = static_cast<int>(shapes_.size());
  for (flatbuffers::uoffset_t i = 0; i < op.inputs()->size(); ++i) {
    const int v = op.inputs()->Get(i);
    if (v < 0 || v >= n_values) return op_error(op, cat("input ", i, " refers to value ", v, " out of range (", n_values, " values)"));
    if (!available_[static_cast<size_t>(v)]) {
      return op_error(op, cat("input ", i, " refers to value ", v, " ", value_desc(v), " that is not produced before it"));
    }
  }
  for (flatbuffers::uoffset_t i = 0; i < op.outputs()->size(); ++i) {
    const int v = op.outputs()->Get(i);
    if (v < 0 || v >= n_values) return op_error(op, cat("output ", i, " refers to value ", v, " out of range (", n_values, " values)"));
    if (available_[static_cast<size_t>(v)]) {
      return op_error(op, cat("output ", i, " writes value ", v, " ", value_desc(v), " that already has a producer"));
    }
  }
  const auto n_tensors = model_.tensors()->size();
  if (op.params()) {
    for (flatbuffers::uoffset_t i = 0; i < op.params()->size(); ++i) {
      const uint32_t t = op.params()->Get(i);
      if (t >= n_tensors) return op_error(op, cat("param ", i, " refers to tensor ", t, " out of range (", n_tensors, " tensors)"));
      if (model_.tensors()->Get(t)->training_only()) {
        return op_error(op, cat("param ", i, " refers to training-only tensor '", model_.tensors()->Get(t)->name()->str(), "'"));
      }
    }
  }
  if (op.attrs_type() > fb::OpAttrs::MAX) {
    return Status::Unsupported(cat(label_, ": ", op_label(op), " has unknown attrs type ", static_cast<int>(op.attrs_type())));
  }
  TRAJRT_RETURN_IF_ERROR(check_op_semantics(op));
  for (int v : *op.outputs()) available_[static_cast<size_t>(v)] = 1;
  return Status::Ok();
}

Status GraphValidator::expect_params(const fb::Op& op, size_t n) {
  const size_t have = op.params() ? op.params()->size() : 0;
  if (have != n) return op_error(op, cat("expects ", n, " params, has ", have));
  return Status::Ok();
}

Status GraphValidator::expect_io(const fb::Op& op, size_t n_in_min, size_t n_in_max, size_t n_out) {
  const size_t n_in = op.inputs()->size();
  if (n_in < n_in_min || n_in > n_in_max) {
    if (n_in_min == n_in_max) return op_error(op, cat("expects ", n_in_min, " inputs, has ", n_in));
    return op_error(op, cat("expects at least ", n_in_min, " inputs, has ", n_in));
  }
  if (op.outputs()->size() != n_out) return op_error(op, cat("expects ", n_out, " outputs, has ", op.outputs()->size()));
  return Status::Ok();
}

Status GraphValidator::expect_param_shape(const fb::Op& op, size_t i, const char* what, const Shape& expected) {
  const fb::Tensor* t = model_.tensors()->Get(op.params()->Get(static_cast<flatbuffers::uoffset_t>(i)));
  const Shape actual = to_shape(t->shape());
  if (actual != expected) {
    return op_error(op, cat(what, " '", t->name()->str(), "' shape ", shape_str(actual), " does not match attrs (expected ",
                            shape_str(expected), ")"));
  }
  return Status::Ok();
}

Status GraphValidator::check_op_semantics(const fb::Op& op) {
  using K = fb::OpKind;
  const size_t kAny = static_cast<size_t>(-1);
  auto attrs_missing = [&](const char* type) { return op_error(op, cat("has no ", type, " attrs")); };
  auto no_attrs = [&]() -> Status {
    if (op.attrs_type() != fb::OpAttrs::NONE) return op_error(op, cat("takes no attrs, has ", fb::EnumNameOpAttrs(op.attrs_type())));
    return Status::Ok();
  };
  auto same_shape_io = [&]() -> Status {
    for (size_t i = 0; i < op.inputs()->size(); ++i) {
      if (!shapes_compatible(in(op, i), out(op, 0))) {
        return op_error(op, cat("input ", i, " ", value_desc(op.inputs()->Get(static_cast<flatbuffers::uoffset_t>(i))),
                                " does not match output ", value_desc(op.outputs()->Get(0))));
      }
    }
    return Status::Ok();
  };

  switch (op.kind()) {
    case K::Linear: {
      const fb::LinearAttrs* a = op.attrs_as_LinearAttrs();
      if (!a) return attrs_missing("LinearAttrs");
      if (!size_ok(a->in_features()) || !size_ok(a->out_features())) return op_error(op, cat("has in/out features outside [1, ", kMaxAttrSize, "]"));
      TRAJRT_RETURN_IF_ERROR(expect_io(op, 1, 1, 1));
      TRAJRT_RETURN_IF_ERROR(expect_params(op, a->bias() ? 2 : 1));
      const fb::Tensor* w = model_.tensors()->Get(op.params()->Get(0));
      if (to_shape(w->shape()) != Shape{a->out_features(), a->in_features()}) {
        return op_error(op, cat("weight '", w->name()->str(), "' shape ", shape_str(to_shape(w->shape())),
                                " does not match attrs in ", a->in_features(), "/out ", a->out_features()));
      }
      if (a->bias()) TRAJRT_RETURN_IF_ERROR(expect_param_shape(op, 1, "bias", {a->out_features()}));
      const Shape& x = in(op, 0);
      const Shape& y = out(op, 0);
      if (x.empty() || !dim_ok(x.back(), a->in_features())) {
        return op_error(op, cat("input ", value_desc(op.inputs()->Get(0)), " last dim does not match in_features ", a->in_features()));
      }
      if (y.size() != x.size() || !dim_ok(y.back(), a->out_features()) ||
          !shapes_compatible(Shape(x.begin(), x.end() - 1), Shape(y.begin(), y.end() - 1))) {
        return op_error(op, cat("output ", value_desc(op.outputs()->Get(0)), " does not match input ",
                                shape_str(x), " with out_features ", a->out_features()));
      }
      return Status::Ok();
    }
    case K::LSTM: {
      const fb::LstmAttrs* a = op.attrs_as_LstmAttrs();
      if (!a) return attrs_missing("LstmAttrs");
      const int in_size = a->input_size(), h = a->hidden_size();
      if (!size_ok(in_size) || !size_ok(h)) return op_error(op, cat("has input/hidden size outside [1, ", kMaxAttrSize, "]"));
      if (a->start() > fb::LstmStart::MAX || a->output() > fb::LstmOutput::MAX) {
        return Status::Unsupported(cat(label_, ": ", op_label(op), " has an unknown start/output mode"));
      }
      const size_t dirs = a->bidirectional() ? 2 : 1;
      const size_t n_in = a->initial_state() ? 3 : 1;
      TRAJRT_RETURN_IF_ERROR(expect_io(op, n_in, n_in, 1));
      TRAJRT_RETURN_IF_ERROR(expect_params(op, 4 * dirs));
      for (size_t d = 0; d < dirs; ++d) {
        TRAJRT_RETURN_IF_ERROR(expect_param_shape(op, 4 * d + 0, "W_ih", {4 * h, in_size}));
        TRAJRT_RETURN_IF_ERROR(expect_param_shape(op, 4 * d + 1, "W_hh", {4 * h, h}));
        TRAJRT_RETURN_IF_ERROR(expect_param_shape(op, 4 * d + 2, "b_ih", {4 * h}));
        TRAJRT_RETURN_IF_ERROR(expect_param_shape(op, 4 * d + 3, "b_hh", {4 * h}));
      }
      const Shape& x = in(op, 0);
      if (x.size() != 2 || !dim_ok(x[1], in_size)) {
        return op_error(op, cat("input ", value_desc(op.inputs()->Get(0)), " is not a [T, ", in_size, "] sequence"));
      }
      for (size_t i = 1; i < n_in; ++i) {
        if (numel(in(op, i)) != -1 && numel(in(op, i)) != h) {
          return op_error(op, cat("initial state input ", i, " ", value_desc(op.inputs()->Get(static_cast<flatbuffers::uoffset_t>(i))),
                                  " does not have hidden_size ", h, " elements"));
        }
      }
      const int expected = static_cast<int>(dirs) * h * (a->output() == fb::LstmOutput::FinalStates ? 2 : 1);
      const Shape& y = out(op, 0);
      if (y.size() != 1 || !dim_ok(y[0], expected)) {
        return op_error(op, cat("output ", value_desc(op.outputs()->Get(0)), " does not match [", expected, "] (",
                                dirs, " direction(s), ", fb::EnumNameLstmOutput(a->output()), ")"));
      }
      return Status::Ok();
    }
    case K::GRUCell: {
      const fb::GruCellAttrs* a = op.attrs_as_GruCellAttrs();
      if (!a) return attrs_missing("GruCellAttrs");
      const int in_size = a->input_size(), h = a->hidden_size();
      if (!size_ok(in_size) || !size_ok(h)) return op_error(op, cat("has input/hidden size outside [1, ", kMaxAttrSize, "]"));
      TRAJRT_RETURN_IF_ERROR(expect_io(op, 2, 2, 1));
      TRAJRT_RETURN_IF_ERROR(expect_params(op, 4));
      TRAJRT_RETURN_IF_ERROR(expect_param_shape(op, 0, "W_ih", {3 * h, in_size}));
      TRAJRT_RETURN_IF_ERROR(expect_param_shape(op, 1, "W_hh", {3 * h, h}));
      TRAJRT_RETURN_IF_ERROR(expect_param_shape(op, 2, "b_ih", {3 * h}));
      TRAJRT_RETURN_IF_ERROR(expect_param_shape(op, 3, "b_hh", {3 * h}));
      if (!shapes_compatible(in(op, 0), {in_size})) return op_error(op, cat("input ", value_desc(op.inputs()->Get(0)), " is not [", in_size, "]"));
      if (!shapes_compatible(in(op, 1), {h})) return op_error(op, cat("hidden input ", value_desc(op.inputs()->Get(1)), " is not [", h, "]"));
      if (!shapes_compatible(out(op, 0), {h})) return op_error(op, cat("output ", value_desc(op.outputs()->Get(0)), " is not [", h, "]"));
      return Status::Ok();
    }
    case K::Concat: {
      TRAJRT_RETURN_IF_ERROR(no_attrs());
      TRAJRT_RETURN_IF_ERROR(expect_io(op, 1, kAny, 1));
      TRAJRT_RETURN_IF_ERROR(expect_params(op, 0));
      int64_t sum = 0;
      for (size_t i = 0; i < op.inputs()->size(); ++i) {
        const Shape& s = in(op, i);
        if (s.empty()) return op_error(op, cat("input ", i, " is a scalar"));
        if (s.back() == kDynamicDim || sum < 0) sum = -1;
        else sum += s.back();
      }
      const Shape& y = out(op, 0);
      if (y.empty() || (sum >= 0 && y.back() != kDynamicDim && y.back() != sum)) {
        return op_error(op, cat("output ", value_desc(op.outputs()->Get(0)), " last dim does not equal the sum of the input dims (", sum, ")"));
      }
      return Status::Ok();
    }
    case K::Relu:
    case K::Tanh:
      TRAJRT_RETURN_IF_ERROR(no_attrs());
      TRAJRT_RETURN_IF_ERROR(expect_io(op, 1, 1, 1));
      TRAJRT_RETURN_IF_ERROR(expect_params(op, 0));
      return same_shape_io();
    case K::LeakyRelu: {
      // Attrs are optional: without them the slope is the schema default 0.01.
      if (op.attrs_type() != fb::OpAttrs::NONE && !op.attrs_as_LeakyReluAttrs()) return attrs_missing("LeakyReluAttrs");
      if (const fb::LeakyReluAttrs* a = op.attrs_as_LeakyReluAttrs(); a && !finite(a->negative_slope())) {
        return op_error(op, "negative_slope is not finite");
      }
      TRAJRT_RETURN_IF_ERROR(expect_io(op, 1, 1, 1));
      TRAJRT_RETURN_IF_ERROR(expect_params(op, 0));
      return same_shape_io();
    }
    case K::Scale: {
      TRAJRT_RETURN_IF_ERROR(no_attrs());
      TRAJRT_RETURN_IF_ERROR(expect_io(op, 2, 2, 1));
      TRAJRT_RETURN_IF_ERROR(expect_params(op, 0));
      if (numel(in(op, 1)) != -1 && numel(in(op, 1)) != 1) return op_error(op, cat("scale input ", value_desc(op.inputs()->Get(1)), " is not [1]"));
      if (!shapes_compatible(in(op, 0), out(op, 0))) {
        return op_error(op, cat("output ", value_desc(op.outputs()->Get(0)), " does not match input ", value_desc(op.inputs()->Get(0))));
      }
      return Status::Ok();
    }
    case K::AdditiveAttention: {
      const fb::AttentionAttrs* a = op.attrs_as_AttentionAttrs();
      if (!a) return attrs_missing("AttentionAttrs");
      if (!size_ok(a->key_size()) || !size_ok(a->query_size()) || !size_ok(a->hidden_size())) return op_error(op, cat("has sizes outside [1, ", kMaxAttrSize, "]"));
      TRAJRT_RETURN_IF_ERROR(expect_io(op, 2, kAny, 1));
      TRAJRT_RETURN_IF_ERROR(expect_params(op, 3));
      TRAJRT_RETURN_IF_ERROR(expect_param_shape(op, 0, "W1", {a->hidden_size(), a->key_size()}));
      TRAJRT_RETURN_IF_ERROR(expect_param_shape(op, 1, "W2", {a->hidden_size(), a->query_size()}));
      TRAJRT_RETURN_IF_ERROR(expect_param_shape(op, 2, "v", {1, a->hidden_size()}));
      if (in(op, 0).empty() || !dim_ok(in(op, 0).back(), a->query_size())) {
        return op_error(op, cat("query ", value_desc(op.inputs()->Get(0)), " last dim does not match query_size ", a->query_size()));
      }
      for (size_t i = 1; i < op.inputs()->size(); ++i) {
        if (in(op, i).empty() || !dim_ok(in(op, i).back(), a->key_size())) {
          return op_error(op, cat("key ", i - 1, " ", value_desc(op.inputs()->Get(static_cast<flatbuffers::uoffset_t>(i))),
                                  " last dim does not match key_size ", a->key_size()));
        }
      }
      if (out(op, 0).empty() || !dim_ok(out(op, 0).back(), a->key_size())) {
        return op_error(op, cat("output ", value_desc(op.outputs()->Get(0)), " last dim does not match key_size ", a->key_size()));
      }
      return Status::Ok();
    }
    case K::Conv2d: {
      const fb::Conv2dAttrs* a = op.attrs_as_Conv2dAttrs();
      if (!a) return attrs_missing("Conv2dAttrs");
      auto pair_ok = [](const flatbuffers::Vector<int32_t>* v, int min) {
        return v && v->size() == 2 && size_ok(v->Get(0), min) && size_ok(v->Get(1), min);
      };
      if (!pair_ok(a->kernel(), 1) || !pair_ok(a->stride(), 1) || !pair_ok(a->padding(), 0)) {
        return op_error(op, "needs kernel and stride of 2 positive ints and padding of 2 non-negative ints");
      }
      if (!size_ok(a->in_channels()) || !size_ok(a->out_channels())) return op_error(op, cat("has channel counts outside [1, ", kMaxAttrSize, "]"));
      TRAJRT_RETURN_IF_ERROR(expect_io(op, 1, 1, 1));
      TRAJRT_RETURN_IF_ERROR(expect_params(op, 2));
      const int kh = a->kernel()->Get(0), kw = a->kernel()->Get(1);
      TRAJRT_RETURN_IF_ERROR(expect_param_shape(op, 0, "weight", {a->out_channels(), a->in_channels(), kh, kw}));
      TRAJRT_RETURN_IF_ERROR(expect_param_shape(op, 1, "bias", {a->out_channels()}));
      const Shape& x = in(op, 0);
      const Shape& y = out(op, 0);
      if (x.size() != 3 || !dim_ok(x[0], a->in_channels())) {
        return op_error(op, cat("input ", value_desc(op.inputs()->Get(0)), " is not [", a->in_channels(), ", H, W]"));
      }
      Shape expected{a->out_channels(), kDynamicDim, kDynamicDim};
      for (int d = 0; d < 2; ++d) {
        const int n = x[static_cast<size_t>(d) + 1];
        if (n == kDynamicDim) continue;
        const int k = a->kernel()->Get(d), s = a->stride()->Get(d), p = a->padding()->Get(d);
        if (int64_t{n} + 2 * p < k) return op_error(op, cat("input ", value_desc(op.inputs()->Get(0)), " is smaller than the kernel"));
        expected[static_cast<size_t>(d) + 1] = static_cast<int>((int64_t{n} + 2 * p - k) / s + 1);
      }
      if (!shapes_compatible(y, expected)) {
        return op_error(op, cat("output ", value_desc(op.outputs()->Get(0)), " does not match the convolution of ",
                                shape_str(x), " (expected ", shape_str(expected), ")"));
      }
      return Status::Ok();
    }
    case K::Flatten: {
      TRAJRT_RETURN_IF_ERROR(no_attrs());
      TRAJRT_RETURN_IF_ERROR(expect_io(op, 1, 1, 1));
      TRAJRT_RETURN_IF_ERROR(expect_params(op, 0));
      const int64_t n_in = numel(in(op, 0)), n_out = numel(out(op, 0));
      if (out(op, 0).size() != 1 || (n_in >= 0 && n_out >= 0 && n_in != n_out)) {
        return op_error(op, cat("output ", value_desc(op.outputs()->Get(0)), " is not the flattened input ", value_desc(op.inputs()->Get(0))));
      }
      return Status::Ok();
    }
    case K::Sum:
    case K::Mean:
    case K::Max:
      return Status::Unsupported(cat(label_, ": ", op_label(op), " is an edge-influence combine ", fb::EnumNameOpKind(op.kind()),
                                     ", which the original Trajectron++ code cannot run at inference: no reference to match"));
    case K::Stack: {
      TRAJRT_RETURN_IF_ERROR(no_attrs());
      TRAJRT_RETURN_IF_ERROR(expect_io(op, 1, kAny, 1));
      TRAJRT_RETURN_IF_ERROR(expect_params(op, 0));
      const Shape& y = out(op, 0);
      if (y.size() != 2 || !dim_ok(y[0], static_cast<int>(op.inputs()->size()))) {
        return op_error(op, cat("output ", value_desc(op.outputs()->Get(0)), " is not [", op.inputs()->size(), ", D]"));
      }
      for (size_t i = 0; i < op.inputs()->size(); ++i) {
        if (!shapes_compatible(in(op, i), {y[1]})) {
          return op_error(op, cat("input ", i, " ", value_desc(op.inputs()->Get(static_cast<flatbuffers::uoffset_t>(i))),
                                  " is not a row [", y[1], "] of output ", value_desc(op.outputs()->Get(0))));
        }
      }
      return Status::Ok();
    }
  }
  return Status::Unsupported(cat(label_, ": op '", str(op.name()), "' has unknown kind ", static_cast<int>(op.kind())));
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
  if (shape && numel(*shape) == -1) return corrupt(cat(label, ": ", role, " ", shape_str(*shape), " has a dynamic dim"));
  return expect_numel(label, shape, role, expected);
}

Status validate_map_encoder(const fb::MapEncoderSpec& m, const std::string& label) {
  const size_t layers = m.hidden_channels()->size();
  if (m.map_channels() <= 0 || m.output_size() <= 0) return corrupt(cat(label, ": map encoder has non-positive channels or output size"));
  if (layers == 0 || m.kernel_sizes()->size() != layers || m.strides()->size() != layers) {
    return corrupt(cat(label, ": map encoder hidden_channels, kernel_sizes and strides must be non-empty and equally long"));
  }
  for (flatbuffers::uoffset_t i = 0; i < layers; ++i) {
    if (m.hidden_channels()->Get(i) <= 0 || m.kernel_sizes()->Get(i) <= 0 || m.strides()->Get(i) <= 0) {
      return corrupt(cat(label, ": map encoder layer ", i, " has a non-positive size"));
    }
  }
  if (m.patch_size()->size() != 4) return corrupt(cat(label, ": map encoder patch_size has ", m.patch_size()->size(), " entries, expected 4"));
  if (!finite(m.dropout())) return corrupt(cat(label, ": map encoder dropout is not finite"));
  return Status::Ok();
}

bool same_state(const flatbuffers::Vector<flatbuffers::Offset<fb::StateDim>>& a,
                const flatbuffers::Vector<flatbuffers::Offset<fb::StateDim>>& b) {
  if (a.size() != b.size()) return false;
  for (flatbuffers::uoffset_t i = 0; i < a.size(); ++i) {
    if (a.Get(i)->quantity()->str() != b.Get(i)->quantity()->str() || a.Get(i)->axis()->str() != b.Get(i)->axis()->str()) return false;
  }
  return true;
}

Status validate_agent(const fb::Model& model, const fb::AgentGraph& agent) {
  using R = fb::ValueRole;
  const fb::Environment& env = *model.environment();
  const fb::Hyperparameters& hp = *model.hyperparameters();
  const std::string type = agent.node_type()->str();
  const std::string label = cat("agent '", type, "'");
  const fb::NodeType* nt = find_node_type(env, type);
  if (!nt) return corrupt(cat(label, " is not an environment node type"));
  if (!same_state(*agent.state(), *nt->state())) return corrupt(cat(label, " state layout differs from its environment node type"));
  TRAJRT_RETURN_IF_ERROR(validate_state(*agent.pred_state(), label + " pred_state"));
  for (const fb::EdgeType* e : *agent.edge_types()) {
    const std::string elabel = cat(label, " edge type '", e->name()->str(), "'");
    if (!find_node_type(env, e->src()->str()) || !find_node_type(env, e->dst()->str())) {
      return corrupt(cat(elabel, " references an unknown node type (", e->src()->str(), "->", e->dst()->str(), ")"));
    }
    if (!finite(e->attention_radius()) || e->attention_radius() <= 0) return corrupt(cat(elabel, " attention radius must be finite and > 0"));
    if (e->neighbor_state_dim() <= 0) return corrupt(cat(elabel, " neighbor_state_dim must be > 0"));
  }

  const int64_t latent = int64_t{hp.latent_n()} * hp.latent_k();
  const int64_t m = hp.gmm_components();
  const int64_t p = agent.pred_state()->size();

  GraphValidator encoder(model, agent, label + " encoder");
  TRAJRT_RETURN_IF_ERROR(encoder.run(*agent.encoder(), {{R::NodeHistory}, {R::Condition, R::LatentLogits}}));
  TRAJRT_RETURN_IF_ERROR(expect_numel(label + " encoder", encoder.output_shape(R::LatentLogits), "LatentLogits", latent));
  if (encoder.reads(R::MapPatch) && !agent.map_encoder()) return corrupt(cat(label, " encoder reads a MapPatch but has no map_encoder spec"));
  if (agent.map_encoder()) TRAJRT_RETURN_IF_ERROR(validate_map_encoder(*agent.map_encoder(), label));

  GraphValidator initial(model, agent, label + " decoder_initial");
  TRAJRT_RETURN_IF_ERROR(initial.run(*agent.decoder_initial(), {{}, {R::DecoderHidden, R::DecoderAction}}));
  GraphValidator step(model, agent, label + " decoder_step");
  TRAJRT_RETURN_IF_ERROR(step.run(*agent.decoder_step(), {{R::DecoderAction, R::DecoderHidden},
                                                           {R::DecoderHidden, R::GmmLogPis, R::GmmMus, R::GmmLogSigmas, R::GmmCorrs}}));
  const std::string step_label = label + " decoder_step";
  TRAJRT_RETURN_IF_ERROR(expect_numel(step_label, step.output_shape(R::GmmLogPis), "GmmLogPis", m));
  TRAJRT_RETURN_IF_ERROR(expect_numel(step_label, step.output_shape(R::GmmMus), "GmmMus", m * p));
  TRAJRT_RETURN_IF_ERROR(expect_numel(step_label, step.output_shape(R::GmmLogSigmas), "GmmLogSigmas", m * p));
  TRAJRT_RETURN_IF_ERROR(expect_numel(step_label, step.output_shape(R::GmmCorrs), "GmmCorrs", m));
  TRAJRT_RETURN_IF_ERROR(expect_numel(step_label, step.input_shape(R::LatentSample), "LatentSample", latent));
  TRAJRT_RETURN_IF_ERROR(expect_numel(label + " decoder_initial", initial.input_shape(R::LatentSample), "LatentSample", latent));
  // The step body is a loop: what it carries must have the same size on both sides.
  const int64_t hidden = numel(*step.input_shape(R::DecoderHidden));
  if (hidden >= 0) {
    TRAJRT_RETURN_IF_ERROR(expect_numel(step_label, step.output_shape(R::DecoderHidden), "output DecoderHidden", hidden));
    TRAJRT_RETURN_IF_ERROR(expect_numel(label + " decoder_initial", initial.output_shape(R::DecoderHidden), "DecoderHidden", hidden));
  }
  const int64_t action = numel(*step.input_shape(R::DecoderAction));
  if (action >= 0) {
    TRAJRT_RETURN_IF_ERROR(expect_numel(label + " decoder_initial", initial.output_shape(R::DecoderAction), "DecoderAction", action));
  }

  const fb::Dynamics& dyn = *agent.dynamics();
  if (dyn.kind() > fb::DynamicsKind::MAX) return Status::Unsupported(cat(label, " has unknown dynamics kind ", static_cast<int>(dyn.kind())));
  if (dyn.limits()) {
    for (const fb::DynamicsLimit* l : *dyn.limits()) {
      if (!finite(l->value())) return corrupt(cat(label, " dynamics limit '", l->name()->str(), "' is not finite"));
    }
  }
  if (dyn.kind() == fb::DynamicsKind::Unicycle && !dyn.initializer()) {
    return corrupt(cat(label, " has Unicycle dynamics without an initializer graph"));
  }
  bool reads_robot = encoder.reads(R::RobotPresent) || encoder.reads(R::RobotFuture) || step.reads(R::RobotStep);
  if (dyn.initializer()) {
    // The Unicycle rule, checked here only (the predictors rely on it): its heading
    // correction reads [x, heading], the condition x and one heading, and writes one value.
    const bool unicycle = dyn.kind() == fb::DynamicsKind::Unicycle;
    const std::string init_label = label + " dynamics initializer";
    GraphValidator init(model, agent, init_label);
    GraphRequirements req{{}, {R::HeadingCorrection}};
    if (unicycle) req.inputs = {R::Condition, R::VelocityHeading};
    TRAJRT_RETURN_IF_ERROR(init.run(*dyn.initializer(), req));
    TRAJRT_RETURN_IF_ERROR(expect_numel(init_label, init.output_shape(R::HeadingCorrection), "HeadingCorrection", 1));
    if (unicycle) {
      TRAJRT_RETURN_IF_ERROR(expect_static_numel(init_label, init.output_shape(R::HeadingCorrection), "HeadingCorrection", 1));
      TRAJRT_RETURN_IF_ERROR(expect_static_numel(init_label, init.input_shape(R::VelocityHeading), "VelocityHeading", 1));
      const int64_t x = numel(*encoder.output_shape(R::Condition));
      TRAJRT_RETURN_IF_ERROR(expect_static_numel(init_label, init.input_shape(R::Condition), "Condition", x));
    }
  }
  if (reads_robot && (!model.robot_state() || model.robot_state()->size() == 0)) {
    return corrupt(cat(label, " reads the robot but the model has no robot_state"));
  }
  return Status::Ok();
}

}  // namespace

Status validate_model(const fb::Model& model, const uint8_t* file_start, size_t file_size) {
  TRAJRT_RETURN_IF_ERROR(validate_buffers(model, file_start, file_size));
  TRAJRT_RETURN_IF_ERROR(validate_tensors(model));
  TRAJRT_RETURN_IF_ERROR(validate_environment(*model.environment()));
  TRAJRT_RETURN_IF_ERROR(validate_hyperparameters(*model.hyperparameters()));
  if (model.agents()->size() == 0) return corrupt("model has no agent graphs");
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
