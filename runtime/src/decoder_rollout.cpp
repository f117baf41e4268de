#include "decoder_rollout.h"

#include <atomic>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>

#include <Eigen/Core>

#include "prediction_access.h"
#include "trajrt/dcheck.h"
#include "trajrt/scene_inputs.h"
#include "worker_pool.h"

namespace trajrt::detail {
namespace {

void sample_gaussian(const StepGaussian& g, RowRandom& rng, float out[2]) {
  // mu + L eps with L the Cholesky factor of [[sx^2, r sx sy], [r sx sy, sy^2]] in
  // GMM2D.rsample's closed form [[sx, 0], [r sy, sqrt(1 - r^2) sy]]: exact, and it cannot
  // fail on a degenerate covariance the way a numerical factorization would.
  double e0, e1;
  rng.normal2(e0, e1);
  // Guards (docs/robustness.md), outside any trained model's range so no result changes:
  // sigma capped (step_sigma), and 1 - corr^2 floored at 0 (a corr rounded to |corr| > 1
  // gave sqrt(< 0) = NaN).
  const float sx = step_sigma(g.log_sigma[0]), sy = step_sigma(g.log_sigma[1]);
  const float r = g.corr, rc = std::sqrt(std::max(0.f, 1.f - r * r));
  const Eigen::Matrix2f L = (Eigen::Matrix2f() << sx, 0.f, r * sy, rc * sy).finished();
  const Eigen::Vector2f x =
      Eigen::Vector2f(g.mu[0], g.mu[1]) + L * Eigen::Vector2f(static_cast<float>(e0), static_cast<float>(e1));
  out[0] = x[0];
  out[1] = x[1];
}

ControlGaussian control_of(const StepGaussian& g) {
  return {{g.mu[0], g.mu[1]}, {g.log_sigma[0], g.log_sigma[1]}, g.corr};
}

}  // namespace

size_t DecoderRollout::group_rows(size_t rows) {
  size_t groups = 0;
  for (size_t r = 0; r < rows; ++r)
    if (r == 0 || row_agent_[r] != row_agent_[r - 1]) group_begin_[groups++] = r;
  group_begin_[groups] = rows;
  return groups;
}

Status DecoderRollout::prepare(const std::vector<AgentRuntime>& agents, std::shared_ptr<const DecoderStep0> step0,
                               size_t tile_rows, int horizon, const kernels::KernelTable& kernels, Precision precision,
                               const DecoderRollout* share_weights) {
  TRAJRT_DCHECK(step0 && step0->size() == agents.size());
  step0_ = std::move(step0);
  tile_ = tile_rows;
  horizon_ = horizon;
  kernels_ = &kernels;
  exec_.clear();
  exec_.resize(agents.size());
  size_t widest_x = 1, widest_h3 = 1, widest_n = 1;
  offsets_.clear();
  arena_bytes_ = 0;
  for (size_t ai = 0; ai < agents.size(); ++ai) {
    const AgentModel& def = *agents[ai].def;
    TRAJRT_RETURN_IF_ERROR(exec_[ai].initial.prepare(def.decoder_initial, tile_rows, kernels));
    // z and x stay fixed over a rollout: hoist their part of the GRU input.
    TRAJRT_RETURN_IF_ERROR(exec_[ai].step.prepare(def.decoder_step, tile_rows, kernels,
                                                  decoder_loop_invariants(def.decoder_step), true, precision));
    if (share_weights && ai < share_weights->exec_.size()) {
      exec_[ai].initial.share_weights_of(share_weights->exec_[ai].initial);
      exec_[ai].step.share_weights_of(share_weights->exec_[ai].step);
    }
    widest_x = std::max(widest_x, static_cast<size_t>(agents[ai].X));
    widest_h3 = std::max(widest_h3, 3 * static_cast<size_t>(agents[ai].H));
    widest_n = std::max(widest_n, static_cast<size_t>(agents[ai].latent_n));
    for (GraphExecutor* e : {&exec_[ai].initial, &exec_[ai].step}) {
      offsets_.push_back(arena_bytes_);
      arena_bytes_ += (e->arena_bytes() + 63) / 64 * 64;
    }
  }
  const size_t PH = static_cast<size_t>(horizon);
  step_gmm_.resize(tile_rows * PH);
  actions_.resize(tile_rows * PH * 2);
  row_agent_.resize(tile_rows);
  row_z_.resize(tile_rows);
  row_hot_.resize(tile_rows * widest_n);
  row_sample_.resize(tile_rows);
  row_rng_.resize(tile_rows);
  group_begin_.resize(tile_rows + 1);
  group_x_.resize(tile_rows * widest_x);
  group_sum_.resize(tile_rows * widest_h3);
  gh0_.resize(tile_rows * widest_h3);
  return Status::Ok();
}

void DecoderRollout::bind(unsigned char* arena) {
  size_t next = 0;
  for (Executors& e : exec_) {
    e.initial.bind(arena + offsets_[next++]);
    e.step.bind(arena + offsets_[next++]);
  }
}

// Each tile of the job's rows: set up z, x and the state, run the initial graph, roll the
// step graph over the horizon, integrate the dynamics and write the outputs. The phases
// are called once per tile; their loops over rows and steps are inside them.
void DecoderRollout::decode(const std::vector<AgentRuntime>& agents, const DecodeJob& job, float dt, Prediction& out) {
  const AgentRuntime& ar = agents[job.agent_type];
  Executors& exec = exec_[job.agent_type];
  for (size_t first = job.row_begin; first < job.row_end; first += tile_) {
    const size_t rows = std::min(tile_, job.row_end - first);
    set_up_rows(ar, job, first, rows, exec.initial, out);
    exec.initial.run(rows, nullptr);
    start_step_loop(ar, job, rows, exec);
    roll_steps(ar, job, rows, exec.step);
    write_outputs(ar, job, rows, dt, out);
  }
}

// Row set-up of rows [first, first + rows): which batch entry and mode or sample each row
// decodes, its z, its condition and its current state in the initial graph's inputs.
void DecoderRollout::set_up_rows(const AgentRuntime& ar, const DecodeJob& job, size_t first, size_t rows,
                                 GraphExecutor& init, Prediction& out) {
  using PA = PredictionAccess;
  const PredictRequest& request = *job.request;
  const size_t Ks = static_cast<size_t>(ar.K), Ns = static_cast<size_t>(ar.latent_n);
  const bool table = job.kind == RowKind::mode && job.table;
  float* z = ar.di_z >= 0 ? init.value(ar.di_z) : nullptr;
  for (size_t r = 0; r < rows; ++r) {
    const size_t idx = first + r;
    const size_t b = table ? ar.table_agent[idx] : idx / job.per_agent;
    const size_t j = table ? 0 : idx % job.per_agent;
    const size_t slot = static_cast<size_t>(ar.out_slot[b]);
    row_agent_[r] = b;
    row_sample_[r] = static_cast<int>(j);
    if (table) {
      row_z_[r] = ar.table_z[idx];
    } else if (job.kind == RowKind::mode) {
      row_z_[r] = job.all_modes ? static_cast<int>(j) : PA::agent(out, slot).most_likely_z;
    } else {
      row_rng_[r] = RowRandom(request.seed, ar.scene_index[b], j);
      row_z_[r] = request.prune_sampling
                      ? row_rng_[r].categorical(PA::pz(out, slot), ar.modes)
                      // each latent from its own row (the original's
                      // OneHotCategorical over [N][K]); N = 1: one draw
                      : row_rng_[r].categorical_rows(PA::latent_pz(out, slot), ar.latent_n, ar.latent_k);
    }
    int* hot = &row_hot_[r * Ns];
    mode_hot_columns(row_z_[r], ar.latent_n, ar.latent_k, hot);
    if (z) {
      std::fill(z + r * Ks, z + (r + 1) * Ks, 0.f);
      for (size_t n = 0; n < Ns; ++n) z[r * Ks + static_cast<size_t>(hot[n])] = 1.f;
    }
    if (ar.di_x >= 0)
      std::memcpy(init.value(ar.di_x) + r * static_cast<size_t>(ar.X),
                  ar.encoder.value(ar.out_condition) + b * static_cast<size_t>(ar.X),
                  static_cast<size_t>(ar.X) * sizeof(float));
    const float* hist = ar.encoder.value(ar.in_history) + b * ar.encoder.size(ar.in_history);
    std::memcpy(init.value(ar.di_state) + r * static_cast<size_t>(ar.D),
                hist + static_cast<size_t>(ar.T - 1) * static_cast<size_t>(ar.D),
                static_cast<size_t>(ar.D) * sizeof(float));
  }
}

// The step graph's inputs before step 0: z, x and the initial graph's hidden state and
// action. Step inputs that stay fixed over the rollout; the rows of one agent share x, and
// z is one-hot (row_z_): the hoisted products are per agent plus a gather per row.
void DecoderRollout::start_step_loop(const AgentRuntime& ar, const DecodeJob& job, size_t rows, Executors& exec) {
  GraphExecutor& init = exec.initial;
  GraphExecutor& step_body = exec.step;
  const size_t Ks = static_cast<size_t>(ar.K), Ns = static_cast<size_t>(ar.latent_n), H = static_cast<size_t>(ar.H);
  const float* z = ar.di_z >= 0 ? init.value(ar.di_z) : nullptr;
  if (ar.ds_z >= 0) std::memcpy(step_body.value(ar.ds_z), z, rows * Ks * sizeof(float));
  if (ar.ds_x >= 0)
    std::memcpy(step_body.value(ar.ds_x), init.value(ar.di_x), rows * static_cast<size_t>(ar.X) * sizeof(float));
  const size_t groups = group_rows(rows);
  step_body.begin_loop(rows, LoopRows{row_hot_.data(), group_begin_.data(), groups, Ns});
  const Step0Term& s0 = (*step0_)[job.agent_type];
  if (s0.on) {
    // Step 0's W_hh·h0 + b_hh = T[z] + U·x + c: one product per agent, a gather per row.
    const size_t H3 = 3 * H, X = s0.X;
    const float* x_rows = init.value(ar.di_x);
    for (size_t g = 0; g < groups; ++g) std::memcpy(&group_x_[g * X], x_rows + group_begin_[g] * X, X * sizeof(float));
    kernels_->linear_packed(group_x_.data(), X, groups, X, s0.packed_x.data(), s0.bias.data(), H3, group_sum_.data(),
                            H3, false);
    for (size_t g = 0; g < groups; ++g)
      for (size_t r = group_begin_[g]; r < group_begin_[g + 1]; ++r) {
        const float* u = &group_sum_[g * H3];
        float* dst = &gh0_[r * H3];
        const float* t = &s0.table_z[static_cast<size_t>(row_hot_[r * Ns]) * H3];
        for (size_t j = 0; j < H3; ++j) dst[j] = u[j] + t[j];
        for (size_t n = 1; n < Ns; ++n) {
          t = &s0.table_z[static_cast<size_t>(row_hot_[r * Ns + n]) * H3];
          for (size_t j = 0; j < H3; ++j) dst[j] += t[j];
        }
      }
  }
  std::memcpy(step_body.value(ar.ds_h), init.value(ar.do_h), rows * H * sizeof(float));
  std::memcpy(step_body.value(ar.ds_a), init.value(ar.do_a), rows * 2 * sizeof(float));
}

// The step graph over the horizon: each step's GMM into step_gmm_, and the action fed
// back (the mean for modes, a draw for samples).
void DecoderRollout::roll_steps(const AgentRuntime& ar, const DecodeJob& job, size_t rows, GraphExecutor& step_body) {
  const int PH = horizon_;
  const size_t PHs = static_cast<size_t>(PH);
  const Step0Term& s0 = (*step0_)[job.agent_type];
  for (int step = 0; step < PH; ++step) {
    if (ar.ds_robot >= 0) {
      // Step k reads robot row k: the present at k = 0, then the future t+1, t+2, ...
      const size_t Dr = static_cast<size_t>(ar.Dr);
      for (size_t r = 0; r < rows; ++r) {
        const size_t b = row_agent_[r];
        const float* src =
            step == 0 ? ar.encoder.value(ar.in_robot_present) + b * Dr
                      : ar.encoder.value(ar.in_robot_future) + b * Dr * PHs + static_cast<size_t>(step - 1) * Dr;
        std::memcpy(step_body.value(ar.ds_robot) + r * Dr, src, Dr * sizeof(float));
      }
    }
    if (s0.on) step_body.op_state(s0.gru_op).recurrent = step == 0 ? gh0_.data() : nullptr;
    step_body.run(rows, nullptr);
    const float* mus = step_body.value(ar.so_mus);
    const float* ls = step_body.value(ar.so_log_sigmas);
    const float* cs = step_body.value(ar.so_corrs);
    float* a_next = step_body.value(ar.ds_a);
    for (size_t r = 0; r < rows; ++r) {
      StepGaussian& g = step_gmm_[r * PHs + static_cast<size_t>(step)];
      g = {{mus[2 * r], mus[2 * r + 1]}, {ls[2 * r], ls[2 * r + 1]}, cs[r]};
      if (job.kind == RowKind::mode) {
        a_next[2 * r] = g.mu[0];
        a_next[2 * r + 1] = g.mu[1];
      } else {
        sample_gaussian(g, row_rng_[r], &a_next[2 * r]);
      }
    }
    step_body.swap_values(ar.ds_h, ar.so_h);  // h_next is the next step's h: no copy
  }
}

// Dynamics and outputs: each row's controls integrated into the Prediction outputs its
// request asks for (a sample; or a mode's trajectory and controls, the most likely ones, the
// full distribution's component).
void DecoderRollout::write_outputs(const AgentRuntime& ar, const DecodeJob& job, size_t rows, float dt,
                                   Prediction& out) {
  using PA = PredictionAccess;
  const PredictRequest& request = *job.request;
  const int PH = horizon_;
  const size_t PHs = static_cast<size_t>(PH);
  for (size_t r = 0; r < rows; ++r) {
    const size_t b = row_agent_[r];
    const size_t slot = static_cast<size_t>(ar.out_slot[b]);
    const double* cur = SceneInputs::state_at(job.scene->agents[ar.scene_index[b]], job.t);
    const float p0[2] = {static_cast<float>(cur[0]), static_cast<float>(cur[1])};
    const StepGaussian* g = &step_gmm_[r * PHs];
    auto integrate = [&](const float* controls, float* positions) {
      if (ar.unicycle)
        integrate_unicycle(ar.start[b], controls, PH, dt, positions);
      else if (ar.linear)
        integrate_linear(controls, PH, positions);
      else
        integrate_single_integrator(p0, controls, PH, dt, positions);
    };
    auto integrate_distribution = [&](Gaussian2* dist) {
      if (ar.unicycle)
        integrate_unicycle_distribution(ar.start[b], g, PH, dt, dist);
      else if (ar.linear)
        integrate_linear_distribution(g, PH, dist);
      else
        integrate_single_integrator_distribution(p0, g, PH, dt, dist);
    };
    float* act = &actions_[r * PHs * 2];
    if (job.kind == RowKind::sample) {
      // The returned sample is a second, independent draw from the per-step GMMs.
      for (size_t s = 0; s < PHs; ++s) sample_gaussian(g[s], row_rng_[r], &act[2 * s]);
      integrate(act, PA::sample(out, slot, row_sample_[r]));
      continue;
    }
    for (size_t s = 0; s < PHs; ++s) act[2 * s] = g[s].mu[0], act[2 * s + 1] = g[s].mu[1];
    const int zk = row_z_[r];
    const bool is_ml = zk == PA::agent(out, slot).most_likely_z;
    if (job.all_modes) {
      integrate(act, PA::mode(out, slot, zk));
      ControlGaussian* mc = PA::mode_controls(out, slot, zk);
      for (size_t k = 0; k < PHs; ++k) mc[k] = control_of(g[k]);
    }
    if (is_ml && request.most_likely) integrate(act, PA::most_likely(out, slot));
    if (is_ml && request.most_likely_distribution) {
      integrate_distribution(PA::most_likely_distribution(out, slot));
      ControlGaussian* mlc = PA::most_likely_controls(out, slot);
      for (size_t k = 0; k < PHs; ++k) mlc[k] = control_of(g[k]);
    }
    if (!request.full_distribution) continue;
    const float log_w = std::log(PA::pz(out, slot)[zk]);
    Gaussian2 pos[kMaxHorizon];
    const bool position = ar.def->dynamics.distribution;
    if (position) integrate_distribution(pos);
    for (int s = 0; s < PH; ++s) {
      MixtureComponent& c = PA::full_distribution(out, slot, s)[zk];
      c.log_weight = log_w;
      if (position) {
        c.gaussian = pos[s];
      } else {
        c.gaussian.mu[0] = g[s].mu[0];
        c.gaussian.mu[1] = g[s].mu[1];
        step_covariance(g[s], c.gaussian.cov);
      }
    }
  }
}

namespace {

// Rows one claim takes: a part's even share when the job fits in one tile per part (so
// that an idle machine splits it as evenly as a static split would), else a quarter of
// it, at least kMinClaimRows and at most a tile. Each claim streams the step's weights
// through the cache once per step, and pays the step's fixed costs (the executor's op
// dispatch, the heads, the dynamics) once per step: 33-row claims (10 agents x 25 modes on
// 2 threads, quartered) made idle calls 7-9 % slower than the static split, and 32-row
// claims at 64-row tiles 8 % slower than 64-row ones. A helper preempted inside its even
// share is what WorkerPool's backoff is for.
constexpr size_t kMinClaimRows = 64;

size_t claim_rows(size_t rows, size_t parts, size_t tile) {
  const size_t share = (rows + parts - 1) / parts;
  if (share <= tile) return share;
  return std::min(tile, std::max((share + 3) / 4, kMinClaimRows));
}

// The rows of the claim that starts with `left` rows unclaimed. A job of many claims ends
// in smaller ones: with claims of `chunk` rows the parts finish up to a claim apart, and the
// caller waited on average half a claim for the last helper (about 2 % of a call at 50
// agents x 25 modes, 20 claims of 64 rows). Once the rows left would give each part fewer
// than two claims, a claim takes half a part's share of them, at least
// kMinTailClaimRows (a 16-row claim costs about 3.5 % more per row than a 64-row one, a
// 32-row claim 1.5 %). A job of few claims (at most kGuidedClaimsPerPart a part at the
// start), or on one thread, keeps its even claims: there the small ones would only add
// their cost.
constexpr size_t kMinTailClaimRows = 16;
constexpr size_t kGuidedClaimsPerPart = 4;

size_t next_claim(size_t left, size_t chunk, size_t parts, bool guided) {
  if (!guided || left >= 2 * parts * chunk) return std::min(chunk, left);
  const size_t half_share = (left + 2 * parts - 1) / (2 * parts);
  return std::min(left, std::min(chunk, std::max(half_share, kMinTailClaimRows)));
}

// How a job of `rows` rows is claimed by `parts` threads: claims of `chunk` rows (claim_rows,
// at most kDeadlineClaimRows under a deadline), `guided` to smaller ones at the end
// (next_claim), and `claims` their number before that.
struct ClaimPlan {
  size_t chunk, claims;
  bool guided;
};

ClaimPlan plan_claims(size_t rows, size_t parts, size_t tile, bool deadline) {
  size_t chunk = claim_rows(rows, parts, tile);
  if (deadline) chunk = std::min(chunk, kDeadlineClaimRows);
  size_t claims = (rows + chunk - 1) / chunk;
  const bool guided = parts > 1 && claims > kGuidedClaimsPerPart * parts;
  if (parts > 1 && !guided && !deadline) {
    // As many claims for each part, as even as the rows allow: 250 rows on 2 threads as
    // 63 + 63 + 63 + 61, not 64 + 64 + 64 + 58 (parts 6 rows apart).
    claims = (claims + parts - 1) / parts * parts;
    chunk = (rows + claims - 1) / claims;
  }
  return {chunk, claims, guided};
}

// Decodes rows [begin, end) of `job`, claimed by the pool's threads; under job.deadline no
// claim starts once it has passed. Returns where the claims stopped: every claim made is
// finished, so the rows decoded are [begin, returned).
size_t claim_and_decode(std::vector<DecoderRollout>& rollouts, WorkerPool& pool,
                        const std::vector<AgentRuntime>& agents, const DecodeJob& job, size_t begin, size_t end,
                        float dt, Prediction& out) {
  struct Claims {
    std::vector<DecoderRollout>& rollouts;
    const std::vector<AgentRuntime>& agents;
    const DecodeJob& job;
    float dt;
    Prediction& out;
    size_t rows, chunk;
    bool guided;
    std::atomic<size_t> next;
    ClaimPacer* pacer;  // with a deadline
    // Claims the next rows into j; false when none are left.
    bool claim(DecodeJob& j) {
      size_t begin = next.load(std::memory_order_relaxed);
      for (;;) {
        if (begin >= rows) return false;
        const size_t n = next_claim(rows - begin, chunk, rollouts.size(), guided);
        if (next.compare_exchange_weak(begin, begin + n, std::memory_order_relaxed)) {
          j.row_begin = begin;
          j.row_end = begin + n;
          return true;
        }
      }
    }
    static size_t run(void* ctx, size_t part) {  // returns the rows this part decoded
      auto* c = static_cast<Claims*>(ctx);
      DecodeJob j = c->job;
      size_t done = 0;
      for (;;) {
        if (c->pacer && !c->pacer->may_start()) return done;
        if (!c->claim(j)) return done;
        c->rollouts[part].decode(c->agents, j, c->dt, c->out);
        done += j.row_end - j.row_begin;
      }
    }
  };
  if (begin >= end) return end;
  const ClaimPlan plan = plan_claims(end - begin, rollouts.size(), rollouts[0].tile_rows(), job.deadline != nullptr);
  std::optional<ClaimPacer> pacer;
  if (job.deadline) pacer.emplace(*job.deadline, rollouts.size());
  Claims claims{rollouts, agents, job, dt, out, end, plan.chunk, plan.guided, {begin}, pacer ? &*pacer : nullptr};
  pool.run(&Claims::run, &claims, end - begin, plan.claims);
  return claims.next.load(std::memory_order_relaxed);  // claims never pass `end`
}

}  // namespace

size_t decode_on_workers(std::vector<DecoderRollout>& rollouts, WorkerPool& pool,
                         const std::vector<AgentRuntime>& agents, const DecodeJob& job, size_t count, float dt,
                         Prediction& out) {
  const AgentRuntime& ar = agents[job.agent_type];
  const bool table = job.kind == RowKind::mode && job.table;
  const size_t rows = table ? ar.table_rows : count * job.per_agent;
  if (!job.deadline) return claim_and_decode(rollouts, pool, agents, job, 0, rows, dt, out);
  // The rows a deadline cannot stop are a job of their own, so that no claim mixes them
  // with rows it could: an expired budget decodes exactly the most likely modes.
  DecodeJob required = job;
  required.deadline = nullptr;
  claim_and_decode(rollouts, pool, agents, required, 0, ar.table_required, dt, out);
  return claim_and_decode(rollouts, pool, agents, job, ar.table_required, rows, dt, out);
}

}  // namespace trajrt::detail
