// PredictionAccess: how the runtime writes a Prediction's buffers (which callers
// only read). One place lists every buffer the rollout fills.
#pragma once

#include "trajrt/model_graph.h"
#include "trajrt/prediction.h"

namespace trajrt::detail {

struct PredictionAccess {
  static AgentPrediction& agent(Prediction& p, size_t slot) { return p.agents_[slot]; }
  static float* pz(Prediction& p, size_t slot) { return &p.pz_[slot * static_cast<size_t>(p.num_modes_)]; }
  static float* pz_unpruned(Prediction& p, size_t slot) {
    return &p.pz_full_[slot * static_cast<size_t>(p.num_modes_)];
  }
  static float* latent_pz(Prediction& p, size_t slot) {
    return &p.latent_pz_[slot * static_cast<size_t>(p.latent_n_ * p.latent_k_)];
  }
  static unsigned char* kept(Prediction& p, size_t slot) { return &p.kept_[slot * static_cast<size_t>(p.num_modes_)]; }
  static int& num_kept(Prediction& p, size_t slot) { return p.num_kept_[slot]; }
  static float& dropped_mass(Prediction& p, size_t slot) { return p.dropped_mass_[slot]; }
  static float& covered_mass(Prediction& p, size_t slot) { return p.covered_mass_[slot]; }
  static float* most_likely(Prediction& p, size_t slot) { return &p.ml_[slot * static_cast<size_t>(p.horizon_) * 2]; }
  static float* mode(Prediction& p, size_t slot, int k) {
    return &p.modes_[(slot * static_cast<size_t>(p.num_modes_) + static_cast<size_t>(k)) *
                     static_cast<size_t>(p.horizon_) * 2];
  }
  static ControlGaussian* mode_controls(Prediction& p, size_t slot, int k) {
    return &p.mode_controls_[(slot * static_cast<size_t>(p.num_modes_) + static_cast<size_t>(k)) *
                             static_cast<size_t>(p.horizon_)];
  }
  static float* sample(Prediction& p, size_t slot, int s) {
    return &p.samples_[(slot * static_cast<size_t>(p.max_samples_) + static_cast<size_t>(s)) *
                       static_cast<size_t>(p.horizon_) * 2];
  }
  static Gaussian2* most_likely_distribution(Prediction& p, size_t slot) {
    return &p.ml_dist_[slot * static_cast<size_t>(p.horizon_)];
  }
  static ControlGaussian* most_likely_controls(Prediction& p, size_t slot) {
    return &p.ml_controls_[slot * static_cast<size_t>(p.horizon_)];
  }
  // For predictors outside the Predictor class (the online one).
  static void set_counts(Prediction& p, size_t agents, int samples) {
    p.num_agents_ = agents, p.num_samples_ = samples;
  }
  static int max_samples(const Prediction& p) { return p.max_samples_; }
  // Whether `p` has the latent shape and horizon of `h` (made by a predictor of that model).
  static bool fits(const Prediction& p, const Hyperparameters& h) {
    return p.latent_n_ == h.latent_n && p.latent_k_ == h.latent_k && p.num_modes_ == h.joint_modes() &&
           p.horizon_ == h.prediction_horizon;
  }
  static int max_condition(const Prediction& p) { return p.max_condition_; }
  static float* condition(Prediction& p, size_t slot) {
    return &p.condition_[slot * static_cast<size_t>(p.max_condition_)];
  }
  static void set_distribution_in_position(Prediction& p, size_t slot, bool v) {
    p.dist_in_position_[slot] = v ? 1 : 0;
  }
  static MixtureComponent* full_distribution(Prediction& p, size_t slot, int step) {
    return &p.full_dist_[(slot * static_cast<size_t>(p.horizon_) + static_cast<size_t>(step)) *
                         static_cast<size_t>(p.num_modes_)];
  }
};

}  // namespace trajrt::detail
