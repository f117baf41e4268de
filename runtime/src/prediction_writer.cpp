#include "prediction_writer.h"

#include <algorithm>
#include <cmath>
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
        latent_distribution(ar.encoder.value(ar.out_logits) + b * static_cast<size_t>(ar.K), ar.latent_n, ar.latent_k,
                            PA::latent_pz(out, slot), pz);
    std::memcpy(PA::pz_unpruned(out, slot), pz, modes * sizeof(float));
    PA::set_distribution_in_position(out, slot, ar.def->dynamics.distribution);
    if (request.keep_condition && ar.X <= PA::max_condition(out))
      std::memcpy(PA::condition(out, slot), ar.encoder.value(ar.out_condition) + b * static_cast<size_t>(ar.X),
                  static_cast<size_t>(ar.X) * sizeof(float));
  }
}

// A mode not decoded (pruned, or past the deadline): NaN path and a zero-weight mixture
// component at every step.
void clear_mode(Prediction& out, size_t slot, int k, int horizon) {
  float* path = PA::mode(out, slot, k);
  std::fill(path, path + horizon * 2, std::numeric_limits<float>::quiet_NaN());
  for (int s = 0; s < horizon; ++s) {
    MixtureComponent& c = PA::full_distribution(out, slot, s)[k];
    c.log_weight = -std::numeric_limits<float>::infinity();
    c.gaussian = Gaussian2{{0.f, 0.f}, {0.f, 0.f, 0.f, 0.f}};
  }
}

int count_kept(const unsigned char* kept, int K) { return static_cast<int>(std::count(kept, kept + K, 1)); }

// Makes a slot's outputs agree with its kept[] mask, the one place that says what a mode
// not held looks like: num_kept, the covered and dropped mass, pz renormalised over the
// kept modes (0 elsewhere) and the other modes cleared. Pruning applies it before the
// decoder runs, a deadline that stopped the decoder after; then `refresh_log_weights`
// rewrites the held modes' mixture weights, which the decoder took from the pz before.
void apply_kept_modes(Prediction& out, size_t slot, int K, bool refresh_log_weights) {
  const unsigned char* kept = PA::kept(out, slot);
  const float* full = PA::pz_unpruned(out, slot);
  float* pz = PA::pz(out, slot);
  double mass = 0.0;
  for (int k = 0; k < K; ++k) mass += kept[k] ? static_cast<double>(full[k]) : 0.0;
  PA::num_kept(out, slot) = count_kept(kept, K);
  PA::covered_mass(out, slot) = static_cast<float>(std::min(1.0, mass));
  PA::dropped_mass(out, slot) = static_cast<float>(std::max(0.0, 1.0 - mass));
  for (int k = 0; k < K; ++k) {
    if (!kept[k]) {
      pz[k] = 0.f;
      clear_mode(out, slot, k, out.horizon());
      continue;
    }
    pz[k] = static_cast<float>(static_cast<double>(full[k]) / mass);
    if (refresh_log_weights)
      for (int s = 0; s < out.horizon(); ++s) PA::full_distribution(out, slot, s)[k].log_weight = std::log(pz[k]);
  }
}

// Latent-mode pruning (mode_pruning.h): each agent's kept modes, pz renormalised over
// them. Without pruning every mode is kept.
void select_kept_modes(const AgentRuntime& ar, const PredictRequest& request, bool pruned, int* order,
                       Prediction& out) {
  const int K = ar.modes;
  for (size_t b = 0; b < ar.count; ++b) {
    const size_t slot = static_cast<size_t>(ar.out_slot[b]);
    unsigned char* kept = PA::kept(out, slot);
    if (pruned) {
      select_modes(PA::pz(out, slot), K, request.prune_mass, request.prune_topk, kept, order);
      kept[PA::agent(out, slot).most_likely_z] = 1;  // the top of pz, unless rounding tied it
      apply_kept_modes(out, slot, K, false);
      continue;
    }
    std::fill(kept, kept + K, static_cast<unsigned char>(1));
    PA::num_kept(out, slot) = K;
    PA::covered_mass(out, slot) = 1.f;
    PA::dropped_mass(out, slot) = 0.f;
  }
}

// The mode-row table the decoder claims from (AgentRuntime::table_*). Pruning alone: each
// agent's kept modes, agent by agent, so that a tile's rows share an agent's x. Under a
// deadline, in the order of PredictRequest::deadline_us: every agent's most likely mode
// first (the rows the deadline cannot stop), then the other kept (agent, mode) pairs by
// descending p(z|x), ties by agent, then mode (so each agent's rows follow the order
// select_modes ranks them in).
void build_mode_table(AgentRuntime& ar, bool by_priority, const Prediction& out) {
  const size_t K = static_cast<size_t>(ar.modes);
  size_t rows = 0;
  if (by_priority)
    for (size_t b = 0; b < ar.count; ++b) {
      ar.table_agent[rows] = b;
      ar.table_z[rows++] = out.agent(static_cast<size_t>(ar.out_slot[b])).most_likely_z;
    }
  const size_t first_ranked = rows;
  for (size_t b = 0; b < ar.count; ++b) {
    const size_t slot = static_cast<size_t>(ar.out_slot[b]);
    for (size_t k = 0; k < K; ++k)
      if (out.mode_kept(slot, static_cast<int>(k)) &&
          !(by_priority && static_cast<int>(k) == out.agent(slot).most_likely_z))
        ar.table_agent[rows++] = b * K + k;  // packed (agent, mode) until sorted
  }
  size_t* ranked = ar.table_agent.data() + first_ranked;
  if (by_priority)
    std::sort(ranked, ranked + (rows - first_ranked), [&](size_t x, size_t y) {
      const float px = out.pz_unpruned(static_cast<size_t>(ar.out_slot[x / K]))[x % K];
      const float py = out.pz_unpruned(static_cast<size_t>(ar.out_slot[y / K]))[y % K];
      return px != py ? px > py : x < y;
    });
  for (size_t r = first_ranked; r < rows; ++r) {
    ar.table_z[r] = static_cast<int>(ar.table_agent[r] % K);
    ar.table_agent[r] /= K;
  }
  ar.table_rows = rows;
  ar.table_required = by_priority ? first_ranked : rows;
}

// After a deadline stopped the decoder at table row `decoded`: the modes of the rows
// after it are not held, and the agents that lost some get their outputs made consistent.
void drop_undecoded_modes(const AgentRuntime& ar, size_t decoded, const PredictRequest& request, Prediction& out) {
  for (size_t r = decoded; r < ar.table_rows; ++r)
    PA::kept(out, static_cast<size_t>(ar.out_slot[ar.table_agent[r]]))[ar.table_z[r]] = 0;
  for (size_t b = 0; b < ar.count; ++b) {
    const size_t slot = static_cast<size_t>(ar.out_slot[b]);
    if (count_kept(PA::kept(out, slot), ar.modes) != PA::num_kept(out, slot))
      apply_kept_modes(out, slot, ar.modes, request.full_distribution);
  }
}

// Decoder rows: agents x samples, then agents x modes (GMM mode fed back, from the mode
// table when pruning or under a deadline), claimed by the worker threads
// (decode_on_workers). Samples go first so that a deadline's budget is what they leave.
void decode(std::vector<AgentRuntime>& agents, size_t agent_type, const PredictRequest& request, bool table,
            DecodeContext& ctx, Prediction& out) {
  AgentRuntime& ar = agents[agent_type];
  const bool all_modes = request.all_modes || request.full_distribution;
  const bool need_ml = request.most_likely || request.most_likely_distribution;
  for (RowKind kind : {RowKind::sample, RowKind::mode}) {
    DecodeJob job;
    job.agent_type = agent_type;
    job.kind = kind;
    job.per_agent = kind == RowKind::mode ? (all_modes ? static_cast<size_t>(ar.modes)
                                             : need_ml ? 1
                                                       : 0)
                                          : static_cast<size_t>(request.num_samples);
    if (job.per_agent == 0) continue;
    job.all_modes = all_modes;
    job.table = table && kind == RowKind::mode;
    if (job.table && ctx.deadline.set()) job.deadline = &ctx.deadline;
    job.request = &request;
    job.scene = &ctx.scene;
    job.t = ctx.t;
    const size_t decoded = decode_on_workers(ctx.rollouts, ctx.pool, agents, job, ar.count, ctx.dt, out);
    if (job.deadline && decoded < ar.table_rows) drop_undecoded_modes(ar, decoded, request, out);
  }
}

}  // namespace

Status check_request(const PredictRequest& request, int max_samples) {
  if (!(request.prune_mass >= 0.0 && request.prune_mass < 1.0) || request.prune_topk < 0)
    return Status::InvalidArgument("prune_mass must be in [0, 1) and prune_topk >= 0");
  if (request.deadline_us < 0)
    return Status::InvalidArgument("deadline_us = " + std::to_string(request.deadline_us) +
                                   " (a budget in microseconds, 0 = none)");
  if (request.num_samples < 0 || request.num_samples > max_samples)
    return Status::CapacityExceeded("num_samples = " + std::to_string(request.num_samples) +
                                    " exceeds max_samples = " + std::to_string(max_samples));
  return Status::Ok();
}

void reserve_batch(AgentRuntime& ar, size_t max_agents) {
  const size_t modes = static_cast<size_t>(std::max(ar.modes, 1));
  ar.start.assign(max_agents, UnicycleState{});
  ar.table_agent.assign(max_agents * modes, 0);
  ar.table_z.assign(max_agents * modes, 0);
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
  // The mode table: the kept modes when pruning, the claim order under a deadline.
  const bool table = all_modes && (pruned || ctx.deadline.set());
  for (AgentRuntime& ar : agents) {
    if (ar.count == 0) continue;
    write_latent_outputs(ar, request, out);
    select_kept_modes(ar, request, pruned, ctx.mode_order, out);
    if (table) build_mode_table(ar, ctx.deadline.set(), out);
  }
  for (size_t ai = 0; ai < agents.size(); ++ai)
    if (agents[ai].count > 0) decode(agents, ai, request, table, ctx, out);
}

}  // namespace trajrt::detail
