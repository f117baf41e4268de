// What both predictors do once their encoders have run: p(z|x) and the condition into
// the Prediction, the latent modes kept under pruning, and the decoder jobs on the
// workers. The offline Predictor and the online incremental encoder differ only in where
// the encodings come from (they call finish_prediction() with their own agents, rollouts
// and scene), so every output kind and every request option means the same in both.
#pragma once

#include <vector>

#include "agent_runtime.h"
#include "deadline.h"
#include "decoder_rollout.h"
#include "trajrt/prediction.h"
#include "trajrt/scene.h"

namespace trajrt::detail {

class WorkerPool;

// The request's own limits (pruning parameters, num_samples <= max_samples), checked
// before anything is predicted.
Status check_request(const PredictRequest& request, int max_samples);

// Sizes the per-call batch vectors of `ar` (scene index, slot, first history index,
// Unicycle start, pruning tables) for up to `max_agents` entries. After bind_encoder.
void reserve_batch(AgentRuntime& ar, size_t max_agents);

struct DecodeContext {
  std::vector<DecoderRollout>& rollouts;  // one per worker
  WorkerPool& pool;
  const Scene& scene;  // the scene the encodings were computed from (current states at t)
  int t = 0;
  float dt = 0.f;
  int* mode_order = nullptr;  // scratch for K^N ints (mode selection)
  Deadline deadline;          // PredictRequest::deadline_us, started when predict() was entered
};

// For every agent of every type (AgentRuntime::count entries, slots in out_slot): writes
// pz, pz_unpruned, latent_pz, most_likely_z, the distribution flag and (keep_condition)
// the condition; selects the kept modes; runs the decoder jobs the request asks for.
void finish_prediction(std::vector<AgentRuntime>& agents, const PredictRequest& request, DecodeContext& ctx,
                       Prediction& out);

}  // namespace trajrt::detail
