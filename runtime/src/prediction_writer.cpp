#include "prediction_writer.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <string>

#include "mode_pruning.h"
#include "prediction_access.h"

namespace trajrt::detail {
namespace {

using PA = PredictionAccess;

void write_latent_outputs(const AgentRuntime& ar, const PredictRequest& request, Prediction& out) {
  const size_t modes = static_cast<size_t>(ar.modes);
  for (size_t b = 0; b < ar.count; ++b) {
    const size_t slot = static_cast<size_t>(ar.out_slot[b]);
    float* pz = PA::pz(out, slot);
    PA::agent(out, slot).most_likely_z =
        latent_distribution(ar.encoder.value(ar.out_logits) + b * static_cast<size_t>(ar.K), ar.latent_n,
                            ar.latent_k, PA::latent_pz(out, slot), pz);
    std::memcpy(PA::pz_unpruned(out, slot), pz, modes * sizeof(float));
    PA::set_distribution_in_position(out, slot, ar.def->dynamics.distribution);
    if (request.keep_condition && ar.X <= PA::max_condition(out))
      std::memcpy(PA::condition(out, slot), ar.encoder.value(ar.out_condition) + b * static_cast<size_t>(ar.X),
                  static_cast<size_t>(ar.X) * sizeof(float));
  }
}

// A pruned mode: NaN path and a zero-weight mixture component at every step.
void clear_mode(Prediction& out, size_t slot, int k, int horizon) {
  float* path = PA::mode(out, slot, k);
  std::fill(path, path + horizon * 2, std::numeric_limits<float>::quiet_NaN());
  for (int s = 0; s < horizon; ++s) {
    MixtureComponent& c = PA::full_distribution(out, slot, s)[k];
    c.log_weight = -std::numeric_limits<float>::infinity();
    c.gaussian = Gaussian2{{0.f, 0.f}, {0.f, 0.f, 0.f, 0.f}};
  }
}

// Latent-mode pruning (mode_pruning.h): each agent's kept modes, pz renormalised over
// them, and the kept-mode row table the decoder reads. Without pruning every mode is kept.
void select_kept_modes(AgentRuntime& ar, const PredictRequest& request, bool pruned, int* order, Prediction& out) {
  const int K = ar.modes;
  size_t rows = 0;
  for (size_t b = 0; b < ar.count; ++b) {
    const size_t slot = static_cast<size_t>(ar.out_slot[b]);
    unsigned char* kept = PA::kept(out, slot);
    float* pz = PA::pz(out, slot);
    if (!pruned) {
      std::fill(kept, kept + K, static_cast<unsigned char>(1));
      PA::num_kept(out, slot) = K;
      PA::dropped_mass(out, slot) = 0.f;
      continue;
    }
    PA::num_kept(out, slot) = select_modes(pz, K, request.prune_mass, request.prune_topk, kept, order);
    double mass = 0.0;
    for (int k = 0; k < K; ++k) mass += kept[k] ? static_cast<double>(pz[k]) : 0.0;
    PA::dropped_mass(out, slot) = static_cast<float>(std::max(0.0, 1.0 - mass));
    ar.pruned_offset[b] = rows;
    for (int k = 0; k < K; ++k) {
      if (!kept[k]) {
        pz[k] = 0.f;
        clear_mode(out, slot, k, out.horizon());
        continue;
      }
      pz[k] = static_cast<float>(static_cast<double>(pz[k]) / mass);
      ar.pruned_agent[rows] = b;
      ar.pruned_z[rows++] = k;
    }
  }
  if (pruned) ar.pruned_offset[ar.count] = rows;
}

// Decoder rows: agents x modes (GMM mode fed back) or agents x samples, claimed by the
// worker threads (decode_on_workers).
void decode(const std::vector<AgentRuntime>& agents, size_t agent_type, const PredictRequest& request, bool pruned,
            DecodeContext& ctx, Prediction& out) {
  const AgentRuntime& ar = agents[agent_type];
  const bool all_modes = request.all_modes || request.full_distribution;
  const bool need_ml = request.most_likely || request.most_likely_distribution;
  for (RowKind kind : {RowKind::mode, RowKind::sample}) {
    DecodeJob job;
    job.agent_type = agent_type;
    job.kind = kind;
    job.per_agent = kind == RowKind::mode ? (all_modes ? static_cast<size_t>(ar.modes) : need_ml ? 1 : 0)
                                          : static_cast<size_t>(request.num_samples);
    if (job.per_agent == 0) continue;
    job.all_modes = all_modes;
    job.pruned = pruned && all_modes;  // mode rows come from the kept table only for the all-modes output
    job.request = &request;
    job.scene = &ctx.scene;
    job.t = ctx.t;
    decode_on_workers(ctx.rollouts, ctx.pool, agents, job, ar.count, ctx.dt, out);
  }
}

}  // namespace

Status check_request(const PredictRequest& request, int max_samples) {
  if (!(request.prune_mass >= 0.0 && request.prune_mass < 1.0) || request.prune_topk < 0)
    return Status::InvalidArgument("prune_mass must be in [0, 1) and prune_topk >= 0");
  if (request.num_samples < 0 || request.num_samples > max_samples)
    return Status::CapacityExceeded("num_samples = " + std::to_string(request.num_samples) +
                                    " exceeds max_samples = " + std::to_string(max_samples));
  return Status::Ok();
}

void reserve_batch(AgentRuntime& ar, size_t max_agents) {
  const size_t modes = static_cast<size_t>(std::max(ar.modes, 1));
  ar.start.assign(max_agents, UnicycleState{});
  ar.pruned_offset.assign(max_agents + 1, 0);
  ar.pruned_agent.assign(max_agents * modes, 0);
  ar.pruned_z.assign(max_agents * modes, 0);
  ar.scene_index.assign(max_agents, 0);
  ar.fhi.assign(max_agents, 0);
  ar.out_slot.assign(max_agents, 0);
}

void finish_prediction(std::vector<AgentRuntime>& agents, const PredictRequest& request, DecodeContext& ctx,
                       Prediction& out) {
  // The kept set is needed for the mode outputs, and for samples when they draw from it
  // (prune_sampling), also in a samples-only request.
  const bool all_modes = request.all_modes || request.full_distribution;
  const bool pruned = (all_modes || (request.prune_sampling && request.num_samples > 0)) &&
                      (request.prune_mass > 0.0 || request.prune_topk > 0);
  for (AgentRuntime& ar : agents) {
    if (ar.count == 0) continue;
    write_latent_outputs(ar, request, out);
    select_kept_modes(ar, request, pruned, ctx.mode_order, out);
  }
  for (size_t ai = 0; ai < agents.size(); ++ai)
    if (agents[ai].count > 0) decode(agents, ai, request, pruned, ctx, out);
}

}  // namespace trajrt::detail
