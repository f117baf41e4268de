#include "trajrt/model.h"

#include <new>

#include "trajrt/model_graph.h"

namespace trajrt {

// The public enums mirror the schema's value for value.
static_assert(static_cast<int>(EdgeStateCombine::Sum) == static_cast<int>(fb::EdgeStateCombine::Sum));
static_assert(static_cast<int>(EdgeStateCombine::Mean) == static_cast<int>(fb::EdgeStateCombine::Mean));
static_assert(static_cast<int>(EdgeStateCombine::Max) == static_cast<int>(fb::EdgeStateCombine::Max) &&
              fb::EdgeStateCombine::Max == fb::EdgeStateCombine::MAX);
static_assert(static_cast<int>(EdgeInfluenceCombine::Attention) ==
              static_cast<int>(fb::EdgeInfluenceCombine::Attention));
static_assert(static_cast<int>(EdgeInfluenceCombine::Sum) == static_cast<int>(fb::EdgeInfluenceCombine::Sum));
static_assert(static_cast<int>(EdgeInfluenceCombine::Mean) == static_cast<int>(fb::EdgeInfluenceCombine::Mean));
static_assert(static_cast<int>(EdgeInfluenceCombine::Max) == static_cast<int>(fb::EdgeInfluenceCombine::Max));
static_assert(static_cast<int>(EdgeInfluenceCombine::BiRnn) == static_cast<int>(fb::EdgeInfluenceCombine::BiRnn) &&
              fb::EdgeInfluenceCombine::BiRnn == fb::EdgeInfluenceCombine::MAX);

namespace {

// Converts the verified FlatBuffers tables into Model structs. Everything is
// already validated (validate_model.h), so this only copies.
class ModelBuilder {
 public:
  ModelBuilder(const fb::Model& root, Model& out, ModelGraph& graph) : root_(root), out_(out), graph_(graph) {}

  void build();

 private:
  static std::string str(const flatbuffers::String* s) { return s ? s->str() : std::string(); }
  template <typename T>
  static std::vector<T> vec(const flatbuffers::Vector<T>* v) {
    return v ? std::vector<T>(v->begin(), v->end()) : std::vector<T>();
  }
  static std::vector<int> ints(const flatbuffers::Vector<int32_t>* v) { return vec<int32_t>(v); }
  static std::vector<StateDim> state(const flatbuffers::Vector<flatbuffers::Offset<fb::StateDim>>* v);
  GraphDef graph(const fb::Graph& g) const;
  OpAttrs attrs(const fb::Op& op) const;
  // build()'s parts, in order.
  void build_environment();
  void build_hyperparameters();
  void build_tensors();
  AgentModel build_agent(const fb::AgentGraph& a) const;

  const fb::Model& root_;
  Model& out_;
  ModelGraph& graph_;
};

std::vector<StateDim> ModelBuilder::state(const flatbuffers::Vector<flatbuffers::Offset<fb::StateDim>>* v) {
  std::vector<StateDim> out;
  if (!v) return out;
  for (const fb::StateDim* d : *v) out.push_back({d->quantity()->str(), d->axis()->str()});
  return out;
}

OpAttrs ModelBuilder::attrs(const fb::Op& op) const {
  switch (op.attrs_type()) {
    case fb::OpAttrs::LinearAttrs: {
      const auto* a = op.attrs_as_LinearAttrs();
      return LinearAttrs{a->in_features(), a->out_features(), a->bias()};
    }
    case fb::OpAttrs::LstmAttrs: {
      const auto* a = op.attrs_as_LstmAttrs();
      return LstmAttrs{a->input_size(), a->hidden_size(), a->bidirectional(),
                       a->start(),      a->output(),      a->initial_state()};
    }
    case fb::OpAttrs::GruCellAttrs: {
      const auto* a = op.attrs_as_GruCellAttrs();
      return GruCellAttrs{a->input_size(), a->hidden_size()};
    }
    case fb::OpAttrs::LeakyReluAttrs:
      return LeakyReluAttrs{op.attrs_as_LeakyReluAttrs()->negative_slope()};
    case fb::OpAttrs::Conv2dAttrs: {
      const auto* a = op.attrs_as_Conv2dAttrs();
      auto pair = [](const flatbuffers::Vector<int32_t>* v) { return std::array<int, 2>{v->Get(0), v->Get(1)}; };
      return Conv2dAttrs{a->in_channels(), a->out_channels(), pair(a->kernel()), pair(a->stride()), pair(a->padding())};
    }
    case fb::OpAttrs::AttentionAttrs: {
      const auto* a = op.attrs_as_AttentionAttrs();
      return AttentionAttrs{a->key_size(), a->query_size(), a->hidden_size()};
    }
    case fb::OpAttrs::NONE:
      break;
  }
  // LeakyRelu without attrs uses the schema default slope.
  if (op.kind() == OpKind::LeakyRelu) return LeakyReluAttrs{};
  return std::monostate{};
}

GraphDef ModelBuilder::graph(const fb::Graph& g) const {
  GraphDef out;
  out.name = str(g.name());
  for (const fb::Value* v : *g.values()) {
    out.values.push_back({v->name()->str(), ints(v->shape()), v->role(), v->edge_type()});
  }
  for (const fb::Op* op : *g.ops()) {
    OpNode node;
    node.kind = op->kind();
    node.name = str(op->name());
    node.inputs = ints(op->inputs());
    node.outputs = ints(op->outputs());
    if (op->params()) {
      for (uint32_t t : *op->params()) node.params.push_back(&graph_.tensors[t]);
    }
    node.attrs = attrs(*op);
    out.ops.push_back(std::move(node));
  }
  out.inputs = ints(g.inputs());
  out.outputs = ints(g.outputs());
  return out;
}

void ModelBuilder::build() {
  out_.schema_version = root_.schema_version();
  if (const fb::Provenance* p = root_.provenance()) {
    out_.provenance = {str(p->checkpoint_file()), str(p->checkpoint_sha256()), str(p->config_file()),
                       str(p->config_sha256()),   str(p->converter_version()), p->random_init_seed()};
  }
  build_environment();
  build_hyperparameters();
  out_.robot_state = state(root_.robot_state());
  build_tensors();  // first: ops point into the tensors
  for (const fb::AgentGraph* a : *root_.agents()) graph_.agents.push_back(build_agent(*a));
}

void ModelBuilder::build_environment() {
  const fb::Environment& env = *root_.environment();
  out_.environment.name = str(env.name());
  out_.environment.dt = env.dt();
  out_.environment.robot_type = str(env.robot_type());
  for (const fb::NodeType* nt : *env.node_types()) {
    out_.environment.node_types.push_back(
        {nt->name()->str(), state(nt->state()), vec(nt->standardization_mean()), vec(nt->standardization_std())});
  }
  for (const fb::AttentionRadius* r : *env.attention_radii()) {
    out_.environment.attention_radii.push_back({r->src()->str(), r->dst()->str(), r->radius()});
  }
}

void ModelBuilder::build_hyperparameters() {
  const fb::Hyperparameters& h = *root_.hyperparameters();
  Hyperparameters& hp = out_.hyperparameters;
  hp.prediction_horizon = h.prediction_horizon();
  hp.minimum_history_length = h.minimum_history_length();
  hp.maximum_history_length = h.maximum_history_length();
  hp.latent_n = h.latent_n();
  hp.latent_k = h.latent_k();
  hp.gmm_components = h.gmm_components();
  hp.dec_rnn_dim = h.dec_rnn_dim();
  hp.enc_rnn_dim_history = h.enc_rnn_dim_history();
  hp.enc_rnn_dim_edge = h.enc_rnn_dim_edge();
  hp.enc_rnn_dim_edge_influence = h.enc_rnn_dim_edge_influence();
  hp.enc_rnn_dim_future = h.enc_rnn_dim_future();
  hp.p_z_x_mlp_dims = h.p_z_x_mlp_dims();
  hp.edge_encoding = h.edge_encoding();
  hp.edge_state_combine = static_cast<EdgeStateCombine>(h.edge_state_combine());
  hp.edge_influence_combine = static_cast<EdgeInfluenceCombine>(h.edge_influence_combine());
  hp.dynamic_edges = h.dynamic_edges();
  hp.edge_addition_filter = vec(h.edge_addition_filter());
  hp.edge_removal_filter = vec(h.edge_removal_filter());
  hp.edge_connection_threshold = h.edge_connection_threshold();
  hp.incl_robot_node = h.incl_robot_node();
  hp.use_map_encoding = h.use_map_encoding();
  hp.offline_scene_graph = h.offline_scene_graph();
  hp.log_p_yt_xz_max = h.log_p_yt_xz_max();
}

// Tensors before the graphs: ops point into this vector, so it must not grow afterwards.
void ModelBuilder::build_tensors() {
  const auto& buffers = *root_.buffers();
  graph_.tensors.reserve(root_.tensors()->size());
  for (const fb::Tensor* t : *root_.tensors()) {
    const fb::Buffer* b = buffers.Get(t->buffer());
    TensorView view;
    view.name = t->name()->str();
    view.shape = ints(t->shape());
    view.size = b->data() ? b->data()->size() / sizeof(float) : 0;
    // Validated 64-byte alignment makes this cast well defined.
    view.data = view.size ? reinterpret_cast<const float*>(b->data()->Data()) : nullptr;
    view.training_only = t->training_only();
    graph_.tensors.push_back(std::move(view));
  }
}

AgentModel ModelBuilder::build_agent(const fb::AgentGraph& a) const {
  AgentModel agent;
  agent.node_type = a.node_type()->str();
  agent.state = state(a.state());
  agent.pred_state = state(a.pred_state());
  for (const fb::EdgeType* e : *a.edge_types()) {
    agent.edge_types.push_back(
        {e->name()->str(), e->src()->str(), e->dst()->str(), e->attention_radius(), e->neighbor_state_dim()});
  }
  agent.encoder = graph(*a.encoder());
  agent.decoder_initial = graph(*a.decoder_initial());
  agent.decoder_step = graph(*a.decoder_step());
  const fb::Dynamics& d = *a.dynamics();
  agent.dynamics.kind = d.kind();
  agent.dynamics.distribution = d.distribution();
  if (d.limits()) {
    for (const fb::DynamicsLimit* l : *d.limits()) agent.dynamics.limits.push_back({l->name()->str(), l->value()});
  }
  if (d.initializer()) agent.dynamics.initializer = graph(*d.initializer());
  if (const fb::MapEncoderSpec* m = a.map_encoder()) {
    agent.map_encoder =
        MapEncoderDef{m->map_channels(),     ints(m->hidden_channels()), ints(m->kernel_sizes()), ints(m->strides()),
                      ints(m->patch_size()), m->heading_state_index(),   m->output_size(),        m->dropout()};
  }
  return agent;
}

int find_role(const GraphDef& g, const std::vector<int>& list, ValueRole role) {
  for (int v : list) {
    if (g.values[static_cast<size_t>(v)].role == role) return v;
  }
  return -1;
}

}  // namespace

int GraphDef::find_input(ValueRole role) const { return find_role(*this, inputs, role); }
int GraphDef::find_output(ValueRole role) const { return find_role(*this, outputs, role); }

Result<std::shared_ptr<const Model>> Model::load(const std::string& path, const LoadOptions& options) {
  auto file = ModelFile::open(path);
  if (!file.ok()) return file.status();
  return from_file(std::move(file).value(), options);
}

Result<std::shared_ptr<const Model>> Model::load_from_bytes(const void* data, size_t size, const LoadOptions& options) {
  auto file = ModelFile::from_bytes(data, size);
  if (!file.ok()) return file.status();
  return from_file(std::move(file).value(), options);
}

Model::Model() : graph_(std::make_unique<ModelGraph>()) {}
Model::~Model() = default;

Result<std::shared_ptr<const Model>> Model::from_file(std::unique_ptr<ModelFile> file, const LoadOptions& options) {
  if (!file) return Status::InvalidArgument("null ModelFile");
  try {
    std::shared_ptr<Model> model(new Model());
    ModelBuilder(file->root(), *model, *model->graph_).build();
    TRAJRT_RETURN_IF_ERROR(check_model_budget(*model, options));
    model->budget = compute_model_budget(*model);
    model->graph_->file_ = std::move(file);
    return std::shared_ptr<const Model>(std::move(model));
  } catch (const std::bad_alloc&) {
    return Status::CapacityExceeded("out of memory while building the model");
  } catch (const std::exception& e) {
    return Status::Internal(std::string("building the model failed: ") + e.what());
  }
}

int condition_size(const AgentModel& agent) {
  const int v = agent.encoder.find_output(ValueRole::Condition);
  if (v < 0) return -1;
  int size = 1;
  for (int d : agent.encoder.values[static_cast<size_t>(v)].shape) size *= d;
  return size;
}

const char* edge_state_combine_name(EdgeStateCombine c) {
  return fb::EnumNameEdgeStateCombine(static_cast<fb::EdgeStateCombine>(c));
}

const char* edge_influence_combine_name(EdgeInfluenceCombine c) {
  return fb::EnumNameEdgeInfluenceCombine(static_cast<fb::EdgeInfluenceCombine>(c));
}

std::vector<std::string> Model::predicted_types() const {
  std::vector<std::string> out;
  for (const AgentModel& a : graph_->agents) out.push_back(a.node_type);
  return out;
}

const AgentModel* ModelGraph::find_agent(std::string_view node_type) const {
  for (const AgentModel& a : agents) {
    if (a.node_type == node_type) return &a;
  }
  return nullptr;
}

const NodeTypeDef* Model::find_node_type(std::string_view name) const {
  for (const NodeTypeDef& n : environment.node_types) {
    if (n.name == name) return &n;
  }
  return nullptr;
}

const TensorView* ModelGraph::find_tensor(std::string_view name) const {
  for (const TensorView& t : tensors) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

float Model::attention_radius(std::string_view src, std::string_view dst) const {
  for (const AttentionRadiusDef& r : environment.attention_radii) {
    if (r.src == src && r.dst == dst) return r.radius;
  }
  return 0.0f;
}

size_t Model::inference_parameter_count() const {
  size_t n = 0;
  for (const TensorView& t : graph_->tensors) {
    if (!t.training_only) n += t.size;
  }
  return n;
}

size_t Model::total_parameter_count() const {
  size_t n = 0;
  for (const TensorView& t : graph_->tensors) n += t.size;
  return n;
}

}  // namespace trajrt
