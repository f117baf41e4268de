// OnlinePredictor: streaming prediction. A robot pushes the agents tracked at each
// step and asks for the prediction now.
//
//   trajrt::OnlinePredictor online(model, {.encoder = trajrt::OnlineEncoder::window});
//   trajrt::Prediction out = online.make_prediction();
//   online.step(t, frame);              // the agents tracked at t (consecutive t)
//   online.predict(request, out);       // every eligible agent at the last step
//   online.agent_id(out.agent(a).scene_index);
//
// Two encoder modes:
//  * window (default): per-agent state buffers holding the last
//    max(maximum_history_length, len(addition filter) - 1 + len(removal filter) - 1) + 1
//    rows, kept as contiguous tracks, and the offline Predictor run on a scene view over
//    them. The predictions equal the offline Predictor's on the full scene at every step
//    (same states, same step): the trained window, first_history_index, the edge ramp
//    (which looks back len(addition) - 1 + len(removal) - 1 steps) and agents that left
//    within len(removal) - 1 steps are all in the buffers. Published accuracy carries over.
//  * incremental: Trajectron++'s online mode (OnlineTrajectron.incremental_forward) step
//    for step, for users migrating from it (../shared/trajectron/GOLDEN_FORMAT_ONLINE.md):
//    each node's history LSTM and each (node, edge type) LSTM are fed one step per step()
//    from their stored state and never truncated to the window; the node input is the
//    standardized newest row with the position part 0; an edge type's stale LSTM state
//    is kept while it has no neighbours and resumed when it reappears; attention is only
//    over the edge types with neighbours now, and the bi-rnn influence over the same types
//    in the order the original's online model keeps them (the order in which they last
//    got a neighbour; zeros with none; from its source: no golden exists); every present
//    node of a predicted type is predicted from its first step (the original has no
//    minimum history online); an agent
//    that vanished lives len(removal filter) - 1 more steps (all-zero input, not predicted)
//    and its state is dropped after that. Robot-conditioned models are refused (the
//    original's online scene runs without a robot). Its predictions differ from offline
//    by up to metres from an agent's second step on: that is the original's behaviour.
//
// Inputs: a FrameAgent gives either the full state row (the model's state layout for its
// type, e.g. precomputed central differences) or positions only (plus the heading for
// types that have one). With positions only, velocity, acceleration and the heading rate
// are derived causally from the previous steps, as derivative_of(causal) does offline:
// v = [x1 - x0, x1 - x0, x2 - x1, ...] / dt, a likewise from v (so a0 = a1 = 0), the
// heading rate from the wrapped heading difference. At an agent's first step its velocity
// is not known yet and is 0; at the second step the first row is rewritten to x1 - x0, so
// from the second step on the buffers hold exactly the offline causal states. (Offline
// causal uses x1 at the first step: while a neighbour is at its first step, window mode
// with positions only sees velocity 0 where offline causal sees x1 - x0.)
// Cost of causal inputs: the released weights were trained on central differences
// (np.gradient, which uses x[t+1]); fed causal ones they lose most of their accuracy:
// eth_attention_radius_3 ML ADE/FDE 0.705/1.676 -> 1.946/3.630, hotel ML ADE 0.201 -> 0.965
// (../shared/docs/published.md; docs/results/online.md for this runtime's numbers). For
// published accuracy online, use weights retrained on causal derivatives.
//
// Memory: create() sizes everything from the options; step() and predict() allocate
// nothing on success (error statuses allocate their message).
// Errors: a bad frame (non-finite value, duplicate id, unknown type, wrong state size,
// more agents than max_agents, an id longer than max_id_length, a non-consecutive t)
// returns a non-ok Status and changes nothing: every agent's state stays as it was.
// Thread-safety: one call at a time per OnlinePredictor.
#pragma once

#include <cstddef>
#include <memory>
#include <string_view>

#include "trajrt/model.h"
#include "trajrt/prediction.h"
#include "trajrt/predictor.h"
#include "trajrt/scene.h"
#include "trajrt/status.h"

namespace trajrt {

enum class OnlineEncoder { window, incremental };

struct OnlineOptions {
  OnlineEncoder encoder = OnlineEncoder::window;
  size_t max_agents = 256;                // agents tracked at once, incl. those kept after leaving
  size_t max_neighbors = 64;              // neighbours of one agent across its edge types
  int max_samples = 100;                  // PredictRequest::num_samples limit
  size_t decoder_tile_rows = 64;          // as PredictorOptions::decoder_tile_rows
  int threads = 1;                        // decoder threads, as PredictorOptions::threads (both encoder modes)
  int spin_us = 300;                      // as PredictorOptions::spin_us
  size_t max_id_length = 64;              // bytes of an agent id
  const char* kernel_path = nullptr;      // as PredictorOptions::kernel_path
  Precision precision = Precision::fp32;  // as PredictorOptions::precision (both encoder modes)
};

struct FrameAgent {
  std::string_view id;    // stable across steps; an agent absent at a step has left
  std::string_view type;  // a node type of the model's environment
  // Full state row (state_dim values of the type's layout), or nullptr for positions only.
  const double* state = nullptr;
  int state_dim = 0;
  double x = 0, y = 0;    // positions-only input (metres)
  double heading = 0;     // positions-only input for types with a heading (radians)
  bool is_robot = false;  // the ego robot (not predicted)
};

struct Frame {
  const FrameAgent* agents = nullptr;
  size_t num_agents = 0;
};

class TRAJRT_API OnlinePredictor {
 public:
  static Result<std::unique_ptr<OnlinePredictor>> create(std::shared_ptr<const Model> model,
                                                         const OnlineOptions& options);
  // Constructor form: check status() (step/predict return it while it is not ok).
  OnlinePredictor(std::shared_ptr<const Model> model, const OnlineOptions& options);
  ~OnlinePredictor();
  OnlinePredictor(const OnlinePredictor&) = delete;
  OnlinePredictor& operator=(const OnlinePredictor&) = delete;

  const Status& status() const;

  // The agents tracked at timestep t. t must be the previous step's t + 1 (any t >= 0
  // for the first step, or after reset()).
  Status step(int t, const Frame& frame);
  // Predicts at the last step: in window mode every agent the offline Predictor would
  // predict at t; in incremental mode every present agent of a predicted type that is
  // not the robot. AgentPrediction::scene_index indexes agent_id() / this step's agents.
  // Incremental mode does not take request.only_agents.
  Status predict(const PredictRequest& request, Prediction& out);
  Prediction make_prediction() const;

  // The map for models that encode one (viewed, not copied: it must outlive the calls).
  void set_map(const SceneMap* map);
  // Forgets every agent (a new stream).
  void reset();

  // Id of the agent a prediction's scene_index names (valid until the next step()).
  std::string_view agent_id(size_t scene_index) const;
  // The precision the decoder runs and, when bf16 was asked for but fp32 runs, why (as
  // Predictor::precision / precision_note; empty otherwise). Both encoder modes.
  Precision precision() const;
  const std::string& precision_note() const;
  // Agents tracked now (incl. those kept after leaving), and the last step's t (-1: none).
  size_t num_tracked() const;
  int last_t() const;
  // The current tracks as a Scene view (valid until the next step()): for checks.
  Scene scene_view() const;
  // Incremental mode: how many inputs the history LSTM / edge-type LSTM of the agent with
  // scene index i has consumed (-1 when it has no node model or no such edge type).
  int history_lstm_steps(size_t scene_index) const;
  int edge_lstm_steps(size_t scene_index, size_t edge_type) const;
  // Incremental mode, for checks: the encoding of edge type `edge_type` (its LSTM output
  // times the edge mask, enc_rnn_dim_edge floats) that the edge influence of agent i read at
  // the last step; nullptr when agent i has no node model or no such edge type. Valid until
  // the next step().
  const float* edge_encoding(size_t scene_index, size_t edge_type) const;

  const Model& model() const { return *model_; }
  const OnlineOptions& options() const { return options_; }

  struct TRAJRT_HIDDEN Impl;

 private:
  std::shared_ptr<const Model> model_;
  OnlineOptions options_;
  std::unique_ptr<Impl> impl_;
};

TRAJRT_API const char* online_encoder_name(OnlineEncoder e);
TRAJRT_API bool parse_online_encoder(std::string_view name, OnlineEncoder& out);

}  // namespace trajrt
