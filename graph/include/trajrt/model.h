// Model: a validated .trajrt file, and the facts about it a caller reads.
//
// Model::load() opens the file (every load-time check: docs/error_policy.md) and
// copies the small metadata into plain structs: the environment (dt, node types and
// their state layouts, attention radii), the hyperparameters and the provenance.
// Weights are not copied: the graph description (agent graphs, ops, tensor views
// into the mapping) is internal to trajrt (graph(), an incomplete type here) and
// lives as long as the Model. Building a Model allocates O(metadata), a few hundred
// KB at most.
//
// This header is part of the installed API: it includes no generated or
// third-party header. Its enums are trajrt's own (model.cpp checks their values
// against the schema's).
//
// Thread-safety: a loaded Model is immutable; share it as
// std::shared_ptr<const Model> between threads freely.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "trajrt/export.h"
#include "trajrt/model_budget.h"
#include "trajrt/status.h"

namespace trajrt {

class ModelFile;    // internal: the checked bytes of the file
struct ModelGraph;  // internal: agent graphs, ops, tensors (trajrt/model_graph.h)

struct StateDim {
  std::string quantity;  // "position"
  std::string axis;      // "x"
};

struct NodeTypeDef {
  std::string name;
  std::vector<StateDim> state;
  std::vector<float> mean;  // standardization, one per state dim
  std::vector<float> std_dev;
};

struct AttentionRadiusDef {
  std::string src;
  std::string dst;
  float radius = 0;
};

struct EnvironmentDef {
  std::string name;
  float dt = 0;
  std::vector<NodeTypeDef> node_types;  // environment order
  std::vector<AttentionRadiusDef> attention_radii;
  std::string robot_type;  // empty when the model has no robot
};

// How an agent's neighbours of one edge type are combined (the schema's values).
enum class EdgeStateCombine : uint8_t { Sum = 0, Mean = 1, Max = 2 };
// How the edge types' encodings are combined into the edge influence.
enum class EdgeInfluenceCombine : uint8_t { Attention = 0, Sum = 1, Mean = 2, Max = 3, BiRnn = 4 };
// The schema's names ("Sum", "BiRnn", ...), or "" for a value outside the enum.
TRAJRT_API const char* edge_state_combine_name(EdgeStateCombine c);
TRAJRT_API const char* edge_influence_combine_name(EdgeInfluenceCombine c);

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

class TRAJRT_API Model {
 public:
  // Each refuses a model over the options' resource limits (model_budget.h).
  static Result<std::shared_ptr<const Model>> load(const std::string& path, const LoadOptions& options = {});
  static Result<std::shared_ptr<const Model>> load_from_bytes(const void* data, size_t size,
                                                              const LoadOptions& options = {});

  // The graph holds pointers into the mapping: never copy or move.
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;
  ~Model();

  uint32_t schema_version = 0;
  Provenance provenance;
  EnvironmentDef environment;
  Hyperparameters hyperparameters;
  std::vector<StateDim> robot_state;
  ModelBudget budget;  // bytes and FLOPs per predicted agent (model_budget.h)

  // The node types the model predicts (those with an agent graph), model order.
  std::vector<std::string> predicted_types() const;
  // nullptr when there is none.
  const NodeTypeDef* find_node_type(std::string_view name) const;
  // Environment attention radius src->dst, or 0 when the pair has none.
  float attention_radius(std::string_view src, std::string_view dst) const;

  // Scalar parameter counts: those inference reads, and all incl. training-only.
  size_t inference_parameter_count() const;
  size_t total_parameter_count() const;

  // trajrt's own view of the graphs (internal header trajrt/model_graph.h).
  const ModelGraph& graph() const { return *graph_; }

 private:
  Model();
  // Takes a file that already passed its checks.
  static Result<std::shared_ptr<const Model>> from_file(std::unique_ptr<ModelFile> file,
                                                        const LoadOptions& options = {});
  std::unique_ptr<ModelGraph> graph_;
};

}  // namespace trajrt
