// ModelGraph: the graph description of a loaded Model, as plain C++ structs
// (internal: not installed; reached as model.graph()).
//
// Model::load() copies the small metadata (names, shapes, attrs) of every agent
// graph into the structs below. Weights are not copied: TensorView::data points
// into the mapping, which the ModelGraph owns, so views stay valid as long as the
// Model lives.
//
// Enums (OpKind, ValueRole, ...) are the generated FlatBuffers ones, so the
// schema stays their one definition.
//
// Thread-safety: immutable once built, as the Model.
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "trajrt/model.h"
#include "trajrt/model_file.h"
#include "trajrt_generated.h"

namespace trajrt {

using fb::DynamicsKind;
using fb::LstmOutput;
using fb::LstmStart;
using fb::OpKind;
using fb::ValueRole;

// One checkpoint parameter, viewing fp32 data inside the model file.
struct TensorView {
  std::string name;
  std::vector<int> shape;
  const float* data = nullptr;  // 64-byte aligned, `size` floats
  size_t size = 0;              // element count == product(shape)
  bool training_only = false;
};

// ---------------------------------------------------------------- op attrs
struct LinearAttrs {
  int in_features = 0;
  int out_features = 0;
  bool bias = true;
};
struct LstmAttrs {
  int input_size = 0;
  int hidden_size = 0;
  bool bidirectional = false;
  LstmStart start = LstmStart::FirstHistoryIndex;
  LstmOutput output = LstmOutput::LastHidden;
  bool initial_state = false;
};
struct GruCellAttrs {
  int input_size = 0;
  int hidden_size = 0;
};
struct LeakyReluAttrs {
  float negative_slope = 0.01f;
};
struct Conv2dAttrs {
  int in_channels = 0;
  int out_channels = 0;
  std::array<int, 2> kernel{};
  std::array<int, 2> stride{};
  std::array<int, 2> padding{};
};
struct AttentionAttrs {
  int key_size = 0;
  int query_size = 0;
  int hidden_size = 0;
};

// monostate for kinds without attrs (Concat, Relu, ...).
using OpAttrs =
    std::variant<std::monostate, LinearAttrs, LstmAttrs, GruCellAttrs, LeakyReluAttrs, Conv2dAttrs, AttentionAttrs>;

struct OpNode {
  OpKind kind = OpKind::Linear;
  std::string name;                       // checkpoint module, e.g. "PEDESTRIAN/p_z_x"
  std::vector<int> inputs;                // GraphDef::values indices
  std::vector<int> outputs;               // GraphDef::values indices
  std::vector<const TensorView*> params;  // into ModelGraph::tensors, in the op kind's order
  OpAttrs attrs;
};

struct ValueDef {
  std::string name;
  std::vector<int> shape;  // per agent, no batch dim; -1 = dynamic length
  ValueRole role = ValueRole::Intermediate;
  int edge_type = -1;  // AgentModel::edge_types index for EdgeNeighbors
};

struct GraphDef {
  std::string name;
  std::vector<ValueDef> values;
  std::vector<OpNode> ops;   // execution order
  std::vector<int> inputs;   // values indices
  std::vector<int> outputs;  // values indices

  // First graph input / output with `role`, or -1.
  int find_input(ValueRole role) const;
  int find_output(ValueRole role) const;
};

struct EdgeTypeDef {
  std::string name;  // "PEDESTRIAN->VEHICLE"
  std::string src;
  std::string dst;
  float attention_radius = 0;
  int neighbor_state_dim = 0;
};

struct DynamicsLimit {
  std::string name;
  float value = 0;
};

struct DynamicsDef {
  DynamicsKind kind = DynamicsKind::SingleIntegrator;
  bool distribution = false;
  std::vector<DynamicsLimit> limits;
  std::optional<GraphDef> initializer;  // Unicycle heading correction
};

struct MapEncoderDef {
  int map_channels = 0;
  std::vector<int> hidden_channels;
  std::vector<int> kernel_sizes;
  std::vector<int> strides;
  std::vector<int> patch_size;
  int heading_state_index = 0;
  int output_size = 0;
  float dropout = 0;
};

struct AgentModel {
  std::string node_type;
  std::vector<StateDim> state;
  std::vector<StateDim> pred_state;
  std::vector<EdgeTypeDef> edge_types;
  GraphDef encoder;
  GraphDef decoder_initial;
  GraphDef decoder_step;
  DynamicsDef dynamics;
  std::optional<MapEncoderDef> map_encoder;
};

// Size of the condition vector x the agent's encoder outputs (what
// PredictRequest::keep_condition copies), -1 when its encoder has none.
int condition_size(const AgentModel& agent);

struct ModelGraph {
  std::vector<AgentModel> agents;
  std::vector<TensorView> tensors;  // Model.tensors order

  // The checked file the tensor views point into.
  const ModelFile& file() const { return *file_; }

  // nullptr when there is none.
  const AgentModel* find_agent(std::string_view node_type) const;
  const TensorView* find_tensor(std::string_view name) const;

  std::unique_ptr<ModelFile> file_;
};

}  // namespace trajrt
