// PredictRequest and Prediction: which outputs a predict() call computes, and
// the caller-owned buffers it writes them into.
//
// A Prediction is sized once for a predictor's capacity
// (Predictor::make_prediction allocates it); predict() then only overwrites it
// and never allocates. Every array is row-major float32 in world metres (or
// the model's pred_state units where noted). Accessors return pointers into
// the buffers, valid until the next predict() into the same Prediction.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "trajrt/export.h"

namespace trajrt {

namespace detail {
struct PredictionAccess;  // the runtime's writer (runtime/src/prediction_access.h)
}

struct PredictRequest {
  // Argmax z with the GMM mode fed back at every step (Trajectron's
  // predict(z_mode=True, gmm_mode=True, full_dist=False)).
  bool most_likely = true;
  // One trajectory per joint latent mode (K^N of them, see Prediction) with the GMM mode
  // fed back, and p(z|x).
  bool all_modes = false;
  // Position-space Gaussian per step of the most-likely path (velocity GMM pushed
  // through the dynamics' linearised covariance propagation).
  bool most_likely_distribution = false;
  // The per-step mixture over all z (weights p(z|x)) in the model's output space:
  // position space when the model's dynamics has distribution = true, else pred_state.
  bool full_distribution = false;
  // N samples: z ~ p(z|x) (each latent drawn from its own row), a GMM sample fed back at every step, the returned path
  // a second independent draw from the per-step GMMs (as the original). Seeded and reproducible for a given seed,
  // whatever the thread count.
  int num_samples = 0;
  uint64_t seed = 0;
  // Copy the condition vector x of every agent into the Prediction (for checks).
  bool keep_condition = false;
  // Latent-mode pruning for all_modes and full_distribution (0 = off): keep the smallest
  // set of (joint) latent modes whose p(z|x) mass reaches 1 - prune_mass, and/or at most
  // prune_topk of them (the most probable first; the most likely mode is always kept). Only kept
  // modes are decoded; pz() then reports the kept probabilities renormalised, pruned
  // modes' paths are NaN and their mixture weights -inf. Samples still draw z from the
  // full p(z|x) unless prune_sampling is set.
  double prune_mass = 0.0;
  int prune_topk = 0;
  bool prune_sampling = false;
  // A time budget for real-time callers, in microseconds from the moment predict() is
  // entered (0 = none): it covers the encoders as well as the decoder (for the online
  // predictor's incremental encoder, which encoded in step(), the decoder). The most-likely
  // path is always computed. all_modes / full_distribution modes are then decoded in order
  // of p(z|x) until the budget is spent: first every agent's most likely mode (always, so a
  // budget already spent yields the most-likely outputs of every agent), then the other
  // (agent, joint mode) pairs of an agent type by descending p(z|x) over all agents of the
  // call, so each agent holds its most probable modes and the decoded set covers as much
  // summed probability as any set of its size that holds them. With several agent types the types are
  // decoded one after another, in the model's order. The deadline is checked between
  // claims of at most 8 rows (kDeadlineClaimRows, runtime/src), so a call overruns it by
  // at most one claim per thread. Modes not decoded look like pruned ones (NaN paths, -inf
  // mixture weights, mode_kept() false) and pz() is renormalised over the held modes;
  // covered_mass() is the p(z|x) mass the held modes cover. Samples and the most-likely
  // distribution are always computed in full. Combines with pruning: the budget then
  // decodes a prefix of the kept modes.
  int64_t deadline_us = 0;
  // Predict only these agents (indices into Scene::agents); null: every eligible agent.
  // Agents listed but not eligible (absent at t, too little history) are skipped.
  const size_t* only_agents = nullptr;
  size_t num_only_agents = 0;
};

// One 2D Gaussian: mean and covariance [[xx, xy], [xy, yy]].
struct Gaussian2 {
  float mu[2];
  float cov[4];
};

// One decoder step's Gaussian in the model's pred_state (control) space.
struct ControlGaussian {
  float mu[2];
  float log_sigma[2];
  float corr;
};

// One mixture component of the full distribution at one step.
struct MixtureComponent {
  float log_weight;  // log of the joint mode's probability, Prediction::pz()
  Gaussian2 gaussian;
};

struct AgentPrediction {
  size_t scene_index = 0;  // index into Scene::agents
  int agent_type = 0;      // index into the model's agents (Model::agents)
  int most_likely_z = 0;   // joint mode of the per-latent argmaxes of p(z|x)
  // Unicycle agents: the initial heading the dynamics start from (velocity direction
  // plus the learned correction), radians; 0 for other dynamics.
  float initial_heading = 0.f;
};

// Latent modes. A model has N categorical latents of K values each (N = 1, K = 25 for
// the released models). The decoder runs once per joint mode c = (k_0, ..., k_{N-1}),
// numbered c = sum_n k_n K^(N-1-n) (the first latent varies slowest, as the original's
// all_z_sep), so there are num_modes() = K^N of them. latent_pz() is p(z|x) per latent,
// [N][K], each row a softmax of its own. pz() is the joint mode probability
// prod_n latent_pz[n][k_n] (for N = 1 equal to latent_pz): the original does not form it,
// but pruning, sampling with prune_sampling, the full distribution's weights and the
// tools need one order over the joint modes.
class TRAJRT_API Prediction {
 public:
  Prediction() = default;
  // Sizes every buffer for up to `max_agents` agents (normally via Predictor::make_prediction).
  // One latent of `latent_k` values:
  Prediction(size_t max_agents, int latent_k, int horizon, int max_samples, int max_condition);
  // `latent_n` latents of `latent_k` values each (latent_k^latent_n joint modes):
  Prediction(size_t max_agents, int latent_n, int latent_k, int horizon, int max_samples, int max_condition);

  size_t num_agents() const { return num_agents_; }
  int horizon() const { return horizon_; }
  int latent_n() const { return latent_n_; }    // N latents
  int latent_k() const { return latent_k_; }    // K values per latent
  int num_modes() const { return num_modes_; }  // K^N joint modes
  int num_samples() const { return num_samples_; }
  size_t capacity() const { return agents_.size(); }
  bool full_distribution_in_position_space(size_t a) const { return dist_in_position_[a] != 0; }

  const AgentPrediction& agent(size_t a) const { return agents_[a]; }
  // Joint mode probabilities [num_modes] (renormalised over the held modes when pruning or a
  // deadline dropped some).
  const float* pz(size_t a) const { return &pz_[a * num_modes_]; }
  // p(z|x) before pruning (equal to pz() when the request prunes nothing), [num_modes].
  const float* pz_unpruned(size_t a) const { return &pz_full_[a * num_modes_]; }
  // p(z|x) per latent, [N][K] (never pruned).
  const float* latent_pz(size_t a) const { return &latent_pz_[a * static_cast<size_t>(latent_n_ * latent_k_)]; }
  // Latent-mode pruning and the deadline: whether mode k was decoded, how many were, the
  // mass dropped.
  bool mode_kept(size_t a, int k) const { return kept_[a * num_modes_ + static_cast<size_t>(k)] != 0; }
  int num_kept_modes(size_t a) const { return num_kept_[a]; }
  float dropped_mass(size_t a) const { return dropped_mass_[a]; }
  // p(z|x) mass of the modes held (decoded, kept): 1 unless pruning or a deadline dropped
  // modes; the sum of pz_unpruned() over the modes with mode_kept().
  float covered_mass(size_t a) const { return covered_mass_[a]; }
  const float* most_likely(size_t a) const { return &ml_[a * horizon_ * 2]; }                          // [PH][2]
  const float* mode(size_t a, int k) const { return &modes_[((a * num_modes_) + k) * horizon_ * 2]; }  // [PH][2]
  const float* sample(size_t a, int s) const {
    return &samples_[((a * max_samples_) + static_cast<size_t>(s)) * horizon_ * 2];
  }
  const Gaussian2* most_likely_distribution(size_t a) const { return &ml_dist_[a * horizon_]; }  // [PH]
  // The decoder's per-step Gaussian of the most-likely path before the dynamics
  // (filled with most_likely_distribution).
  const ControlGaussian* most_likely_controls(size_t a) const { return &ml_controls_[a * horizon_]; }  // [PH]
  // Mode k's per-step decoder Gaussians before the dynamics (filled with all_modes): with the
  // weights p(z|x) they form the per-step action-space mixture Trajectron's full_dist builds.
  const ControlGaussian* mode_controls(size_t a, int k) const {
    return &mode_controls_[(a * num_modes_ + static_cast<size_t>(k)) * horizon_];
  }                                                                      // [PH]
  const MixtureComponent* full_distribution(size_t a, int step) const {  // [num_modes]
    return &full_dist_[(a * horizon_ + step) * num_modes_];
  }
  const float* condition(size_t a) const { return &condition_[a * max_condition_]; }  // [X of its type]

 private:
  friend class Predictor;
  friend struct detail::PredictionAccess;
  size_t num_agents_ = 0;
  int latent_n_ = 0, latent_k_ = 0, num_modes_ = 0;
  int horizon_ = 0, max_samples_ = 0, num_samples_ = 0, max_condition_ = 0;
  std::vector<AgentPrediction> agents_;
  std::vector<float> pz_, pz_full_, latent_pz_, ml_, modes_, samples_, condition_, dropped_mass_, covered_mass_;
  std::vector<unsigned char> kept_;
  std::vector<int> num_kept_;
  std::vector<Gaussian2> ml_dist_;
  std::vector<ControlGaussian> ml_controls_, mode_controls_;
  std::vector<MixtureComponent> full_dist_;
  std::vector<unsigned char> dist_in_position_;
};

}  // namespace trajrt
