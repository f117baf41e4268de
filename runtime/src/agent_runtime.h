// AgentRuntime: what a predictor keeps per agent type — the encoder's executor,
// the value bindings of every graph (found once by role), and the batch of
// agents of that type at the current predict() call.
#pragma once

#include <cstddef>
#include <vector>

#include "dynamics.h"
#include "graph_executor.h"
#include "trajrt/model_graph.h"
#include "trajrt/scene.h"
#include "trajrt/status.h"

namespace trajrt::detail {

constexpr size_t kMaxEdgeTypes = 16;
constexpr int kMaxHorizon = 128;

// What a decoder row computes: a latent mode with the GMM mean fed back, or a sample.
enum class RowKind { mode, sample };

// Floats per row of value v of graph g.
inline size_t value_floats(const GraphDef& g, int v) {
  size_t n = 1;
  for (int d : g.values[static_cast<size_t>(v)].shape) n *= static_cast<size_t>(d > 0 ? d : 0);
  return n;
}

struct AgentRuntime {
  const AgentModel* def = nullptr;
  GraphExecutor encoder, initializer;  // initializer: Unicycle heading correction
  bool unicycle = false;
  bool linear = false;  // Linear dynamics: the decoder output is the prediction (dynamics.h)
  int D = 0, X = 0, K = 0, P = 0, T = 0, Dr = 0, H = 0;  // K: the z width N * K
  int latent_n = 1, latent_k = 0, modes = 0;             // N latents of latent_k values; modes = K^N
  // encoder bindings
  int in_history = -1, in_mask = -1, out_condition = -1, out_logits = -1;
  int in_robot_present = -1, in_robot_future = -1, in_map = -1;
  std::vector<int> in_edges;  // per edge type (or -1)
  // dynamics initializer bindings (Unicycle)
  int ii_x = -1, ii_phi = -1, io_correction = -1;
  // decoder bindings
  int di_z = -1, di_x = -1, di_state = -1, do_h = -1, do_a = -1;
  int ds_z = -1, ds_x = -1, ds_a = -1, ds_h = -1, ds_robot = -1;
  int so_h = -1, so_mus = -1, so_log_sigmas = -1, so_corrs = -1;
  // batch of this type at the current predict()
  std::vector<size_t> scene_index;   // [max_agents]
  std::vector<int> fhi;              // [max_agents]
  std::vector<int> out_slot;         // Prediction slot per batch entry
  std::vector<UnicycleState> start;  // Unicycle initial state per batch entry
  // The mode rows of the all-modes output when pruning or under a deadline, in the order
  // the decoder claims them (prediction_writer.cpp, build_mode_table): row r decodes joint
  // mode table_z[r] of batch entry table_agent[r]. A deadline cannot stop the first
  // table_required rows.
  std::vector<size_t> table_agent;  // [max_agents * modes]
  std::vector<int> table_z;         // [max_agents * modes]
  size_t table_rows = 0, table_required = 0;
  size_t count = 0;
  bool needs_robot() const { return in_robot_future >= 0 || ds_robot >= 0; }
};

// The encoder executor's role values (ar.encoder prepared on graph g: the model's encoder
// or the online one-step rewrite of it) and the sizes they fix: T, D, X, K and the latent
// shape (latent_n, latent_k, modes). The loader guarantees what is bound here
// (docs/error_policy.md): the history input and the condition and logits outputs exist,
// the logits are N * K values, every EdgeNeighbors input names an edge type.
void bind_encoder(AgentRuntime& ar, const GraphDef& g, const Hyperparameters& h);

// Finds the decoder graphs' values by role (di_*, do_*, ds_*, so_*, and P, H), after
// bind_encoder. The loader guarantees their presence and that their sizes agree with the
// encoder's D, X, K (debug checks here); refuses (unsupported) a decoder that predicts other
// than the 2 dims the dynamics integrate. ds_robot is bound, not checked.
Status bind_decoder(AgentRuntime& ar, const AgentModel& def);

// The Unicycle initializer's bindings (ii_x, ii_phi, io_correction), after bind_encoder:
// the loader's Unicycle rule guarantees it reads [x, heading] and writes one value.
void bind_initializer(AgentRuntime& ar);

// Unicycle dynamics: the start state ar.start[b] of rows [0, ar.count) at t, from the
// agents' states (ar.scene_index) and the initializer graph's heading correction on the
// encoder's x (the velocity heading plus the learned correction), as Predictor and the
// online encoder both need.
void start_unicycle(AgentRuntime& ar, const Scene& scene, int t);

// p(z|x) from the latent logits as Trajectron's DiscreteLatent computes it: the mean of
// the logits subtracted before the softmax.
void softmax_centered(const float* logits, int n, float* p);
int argmax(const float* p, int n);

// The N latents' distributions from their N * K logits (row n: logits n*K .. n*K+K-1),
// each row mean-centred and softmaxed on its own into latent_pz [N][K]; the joint mode
// probabilities prod_n latent_pz[n][k_n] into joint_pz [K^N] (see Prediction). Returns
// the joint mode of the per-latent argmaxes (the original's z_mode).
int latent_distribution(const float* logits, int n, int k, float* latent_pz, float* joint_pz);

// Value k_n of latent n in joint mode c (c = sum_n k_n K^(N-1-n)).
inline int mode_latent_value(int c, int n, int latents, int k) {
  for (int i = latents - 1; i > n; --i) c /= k;
  return c % k;
}

// The positions of joint mode c's ones in the decoder's z (N one-hot blocks of K):
// hot[n] = n K + k_n.
inline void mode_hot_columns(int c, int latents, int k, int* hot) {
  for (int n = latents - 1; n >= 0; --n, c /= k) hot[n] = n * k + c % k;
}

}  // namespace trajrt::detail
