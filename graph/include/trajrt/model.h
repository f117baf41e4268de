// Model: a validated .trajrt file as plain C++ structs.
//
// Model::load() opens the file (ModelFile: mmap + every load-time check) and
// copies the small metadata (names, shapes, attrs, hyperparameters) into the
// structs below. Weights are not copied: TensorView::data points into the
// mapping, which the Model owns, so views stay valid as long as the Model
// lives. Building a Model allocates O(metadata), a few hundred KB at most.
//
// Enums (OpKind, ValueRole, ...) are the generated FlatBuffers ones, so the
// schema stays their one definition.
//
// Thread-safety: a loaded Model is immutable; share it as
// std::shared_ptr<const Model> between threads freely.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "trajrt/model_budget.h"
#include "trajrt/model_file.h"
#include "trajrt/status.h"
#include "trajrt_generated.h"

namespace trajrt {

using fb::DynamicsKind;
using fb::EdgeInfluenceCombine;
using fb::EdgeStateCombine;
using fb::LstmOutput;
using fb::LstmStart;
using fb::OpKind;
using fb::ValueRole;

struct StateDim {
  std::string quantity;  // "position"
  std::string axis;      // "x"
};

// One checkpoint parameter, viewing fp32 data inside the model file.
struct TensorView {
  std::string name;
  std::vector<int> shape;
  const float* data = nullptr;  // 64-byte aligned, `size` floats
  size_t size = 0;              // element count == product(shape)
  bool training_only = false;
};

// ---------------------------------------------------------------- op attrs
struct LinearAttrs { int in_features = 0; int out_features = 0; bool bias = true; };
struct LstmAttrs {
  int input_size = 0;
  int hidden_size = 0;
  bool bidirectional = false;
  LstmStart start = LstmStart::FirstHistoryIndex;
  LstmOutput output = LstmOutput::LastHidden;
  bool initial_state = false;
};
struct GruCellAttrs { int input_size = 0; int hidden_size = 0; };
struct LeakyReluAttrs { float negative_slope = 0.01f; };
struct Conv2dAttrs {
  int in_channels = 0;
  int out_channels = 0;
  std::array<int, 2> kernel{};
  std::array<int, 2> stride{};
  std::array<int, 2> padding{};
};
struct AttentionAttrs { int key_size = 0; int query_size = 0; int hidden_size = 0; };

// monostate for kinds without attrs (Concat, Relu, ...).
using OpAttrs = std::variant<std::monostate, LinearAttrs, LstmAttrs, GruCellAttrs, LeakyReluAttrs,
                             Conv2dAttrs, AttentionAttrs>;

struct OpNode {
  OpKind kind = OpKind::Linear;
  std::string name;                        // checkpoint module, e.g. "PEDESTRIAN/p_z_x"
  std::vector<int> inputs;                 // GraphDef::values indices
  std::vector<int> outputs;                // GraphDef::values indices
  std::vector<const TensorView*> params;   // into Model::tensors, in the op kind's order
  OpAttrs attrs;
};

struct ValueDef {
  std::string name;
  std::vector<int> shape;  // per agent, no batch dim; -1 = dynamic length
  ValueRole role = ValueRole::Intermediate;
  int edge_type = -1;      // AgentModel::edge_types index for EdgeNeighbors
};

struct GraphDef {
  std::string name;
  std::vector<ValueDef> values;
  std::vector<OpNode> ops;      // execution order
  std::vector<int> inputs;      // values indices
  std::vector<int> outputs;     // values indices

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

struct DynamicsLimit { std::string name; float value = 0; };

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

struct NodeTypeDef {
  std::string name;
  std::vector<StateDim> state;
  std::vector<float> mean;  // standardization, one per state dim
  std::vector<float> std_dev;
};

struct AttentionRadiusDef { std::string src; std::string dst; float radius = 0; };

struct EnvironmentDef {
  std::string name;
  float dt = 0;
  std::vector<NodeTypeDef> node_types;     // environment order
  std::vector<AttentionRadiusDef> attention_radii;
  std::string robot_type;                  // empty when the model has no robot
};

// Joint latent modes of N categorical latents of K values each: K^N, or -1 when that
// exceeds kMaxJointModes (the loader refuses such models).
inline constexpr int64_t kMaxJointModes = 1024;
inline int64_t joint_latent_modes(int64_t n, int64_t k) {
  if (n < 1 || k < 1) return -1;
  int64_t modes = 1;
  for (int64_t i = 0; i < n; ++i)
    if ((modes *= k) > kMaxJointModes) return -1;
  return modes;
}

struct Hyperparameters {
  int prediction_horizon = 0;
  int minimum_history_length = 0;
  int maximum_history_length = 0;
  int latent_n = 0;
  int latent_k = 0;
  int gmm_components = 0;
  int dec_rnn_dim = 0;
  int enc_rnn_dim_history = 0;
  int enc_rnn_dim_edge = 0;
  int enc_rnn_dim_edge_influence = 0;
  int enc_rnn_dim_future = 0;
  int p_z_x_mlp_dims = 0;
  bool edge_encoding = false;
  EdgeStateCombine edge_state_combine = EdgeStateCombine::Sum;
  EdgeInfluenceCombine edge_influence_combine = EdgeInfluenceCombine::Attention;
  bool dynamic_edges = false;
  std::vector<float> edge_addition_filter;
  std::vector<float> edge_removal_filter;
  float edge_connection_threshold = 0.01f;
  bool incl_robot_node = false;
  bool use_map_encoding = false;
  bool offline_scene_graph = false;
  float log_p_yt_xz_max = 0;
  // The decoder enumerates K^N joint modes; mode c is (k_0, ..., k_{N-1}) with
  // c = sum_n k_n K^(N-1-n) (the first latent varies slowest, as the original).
  int joint_modes() const { return static_cast<int>(joint_latent_modes(latent_n, latent_k)); }
};

struct Provenance {
  std::string checkpoint_file;
  std::string checkpoint_sha256;
  std::string config_file;
  std::string config_sha256;
  std::string converter_version;
  int64_t random_init_seed = -1;  // >= 0: weights are seeded random, not trained
};

class Model {
 public:
  // Each refuses a model over the options' resource limits (model_budget.h).
  static Result<std::shared_ptr<const Model>> load(const std::string& path, const LoadOptions& options = {});
  static Result<std::shared_ptr<const Model>> load_from_bytes(const void* data, size_t size,
                                                              const LoadOptions& options = {});
  // Takes a file that already passed its checks.
  static Result<std::shared_ptr<const Model>> from_file(std::unique_ptr<ModelFile> file,
                                                        const LoadOptions& options = {});

  // Views hold pointers into `tensors` and the mapping: never copy or move.
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  uint32_t schema_version = 0;
  Provenance provenance;
  EnvironmentDef environment;
  Hyperparameters hyperparameters;
  std::vector<StateDim> robot_state;
  std::vector<AgentModel> agents;
  std::vector<TensorView> tensors;  // Model.tensors order
  ModelBudget budget;               // bytes and FLOPs per predicted agent (model_budget.h)

  const ModelFile& file() const { return *file_; }

  // nullptr when there is none.
  const AgentModel* find_agent(std::string_view node_type) const;
  const NodeTypeDef* find_node_type(std::string_view name) const;
  const TensorView* find_tensor(std::string_view name) const;
  // Environment attention radius src->dst, or 0 when the pair has none.
  float attention_radius(std::string_view src, std::string_view dst) const;

  // Scalar parameter counts: those inference reads, and all incl. training-only.
  size_t inference_parameter_count() const;
  size_t total_parameter_count() const;

 private:
  Model() = default;
  std::unique_ptr<ModelFile> file_;
};

}  // namespace trajrt
