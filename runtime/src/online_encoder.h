// OnlineEncoder: the incremental mode of OnlinePredictor — Trajectron++'s online
// encoder (OnlineMultimodalGenerativeCVAE.encoder_forward) step by step, and the
// decoder on its condition vectors.
//
// Each agent type's encoder graph from the model file is rewritten once into a
// one-step graph: its sequence values (node history, neighbour histories and what is
// concatenated from them) get one row, and every LSTM over them runs one step from a
// carried state (the LSTM op's OpState carry_h/carry_c): the node's history LSTM state and
// one state per (node, edge type), kept per tracked agent. The attention over edge
// types only sees the types with neighbours at this step (its OpState key_mask); the
// bi-rnn influence runs over the same types in the order the original's Counter keeps them
// (OnlineBiRnn). The decoder is the offline one (DecoderRollout) reading this graph's
// condition output.
//
// Allocation: create() only.
#pragma once

#include <memory>
#include <vector>

#include "agent_runtime.h"
#include "online_birnn.h"
#include "predictor_core.h"
#include "trajrt/online_predictor.h"
#include "trajrt/scene_inputs.h"

namespace trajrt::detail {

// One tracked agent as the encoder sees it at this step (indexed like the scene view).
struct OnlineNode {
  size_t slot = 0;       // state storage index (stable while the agent is tracked)
  int agent = -1;        // model agent type, -1: not a predicted type
  bool present = false;  // in this step's frame (else kept after leaving: its row is NaN)
  bool robot = false;
  bool fresh = false;  // first step of this agent: zero LSTM states
};

class OnlineEncoder {
 public:
  static Result<std::unique_ptr<OnlineEncoder>> create(const Model& model, const OnlineOptions& options);
  ~OnlineEncoder();

  // Checks what the frame needs beyond its agents (the map of map models).
  Status check_frame(const Frame& frame, const SceneMap* map) const;
  // One online step for every tracked node of a predicted type. `scene` is the view over
  // the buffers (rows at t; NaN rows for agents kept after leaving).
  void encode(const Scene& scene, const int* type_of, const OnlineNode* nodes, int t);
  // Decodes the nodes encoded at the last encode().
  Status predict(const PredictRequest& request, Prediction& out);
  Prediction make_prediction() const;

  const PredictorCore& core() const { return core_; }  // its precision and fallback note
  int history_steps(size_t slot) const { return hist_steps_[slot]; }
  int edge_steps(size_t slot, size_t edge) const;
  // For checks: the encoding of edge type `edge` (its LSTM output times the edge mask) that
  // the edge influence of the node with view index `view` (agent type `agent`) read at the
  // last encode(), [enc_rnn_dim_edge]; nullptr when the node was not encoded or has no such
  // edge type.
  const float* edge_encoding(size_t agent, size_t view, size_t edge) const;

 private:
  OnlineEncoder() = default;
  struct LstmCarry {
    size_t op = 0;
    int edge = -1;  // -1: the history LSTM
    size_t hidden = 0;
    size_t offset = 0;        // into a slot's state block
    std::vector<float> h, c;  // [max_rows][hidden] gathered
  };
  struct AttentionMask {
    size_t op = 0;
    std::vector<int> key_edge;           // edge type per key
    std::vector<unsigned char> present;  // [max_rows][keys]
  };
  struct TypePlan {
    std::unique_ptr<GraphDef> graph;  // the one-step encoder graph
    std::vector<LstmCarry> lstms;
    std::vector<AttentionMask> attention;
    std::vector<float> input_std;              // D: standardization std (positions unused: 0 input)
    std::vector<std::vector<float>> edge_std;  // per edge type, D_nbr (positions: the radius)
    OnlineBiRnn birnn;                         // the bi-rnn influence (inactive for attention)
    std::vector<int> edge_encoding;            // per edge type: the encoding value the influence reads, -1: none
    std::vector<size_t> rows_view;             // batch row -> view index
    size_t rows = 0;                           // rows at the last encode()
    std::vector<unsigned char> edge_present;   // [max_rows][edge types]
  };
  // create()'s phases.
  Status prepare_type(size_t ai);
  Status plan_one_step_graph(const AgentModel& def, size_t max_rows, TypePlan& plan);
  static Status plan_lstm_carry(const AgentModel& def, size_t op, size_t max_rows, TypePlan& plan);
  static Status plan_attention_mask(const AgentModel& def, size_t op, size_t max_rows, TypePlan& plan);
  static void plan_standardization(const Model& model, const AgentModel& def, TypePlan& plan);
  void reserve_state();

  void fill_row(size_t agent, size_t row, const Scene& scene, const int* type_of, const OnlineNode* nodes, int t);
  void run_encoder(AgentRuntime& ar, TypePlan& plan, const OnlineNode* nodes);

  const Model* model_ = nullptr;
  OnlineOptions options_;
  PredictorCore core_;  // kernels, per-type executors (on the one-step graphs), decoder workers, arena
  std::vector<TypePlan> plans_;
  size_t state_floats_ = 0;      // per slot
  std::vector<float> state_;     // [max_agents][state_floats_]
  std::vector<int> hist_steps_;  // [max_agents]
  std::vector<int> edge_steps_;  // [max_agents][kMaxEdgeTypes]
  std::vector<size_t> nbr_index_;
  std::vector<float> nbr_scaling_;
  std::unique_ptr<SceneInputs> inputs_;
  NeighborGrid grid_;  // indexed per encode()
  Scene last_scene_{};
  int last_t_ = -1;
  bool encoded_ = false;
};

}  // namespace trajrt::detail
