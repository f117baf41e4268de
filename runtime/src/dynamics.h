// Dynamics: from the decoder's per-step actions (pred_state space) to world
// positions, and from per-step action Gaussians to position Gaussians.
//
// SingleIntegrator (Trajectron's single_integrator.py): p_k = p_0 + dt * sum_{j<=k} v_j,
// computed as cumsum(v) * dt + p_0 in float32 like the original; covariance
// Sigma_p,k = Sigma_p,k-1 + dt^2 Sigma_v,k, then re-assembled through sigma =
// sqrt(max(diag, 1e-8)) and rho = off-diagonal / (sigma_x sigma_y) as
// GMM2D.from_log_pis_mus_cov_mats does.
//
// Unicycle (unicycle.py), state [x, y, phi, v] and control (omega, a):
// phi_0 = atan2(v0) + learned correction, v = |v0|; the exact update for
// |omega| > 0.01, the second-order one otherwise; covariance F S F^T + G S_u G^T
// with F, G evaluated at the pre-step state. The config's limits are not applied
// (the original does not). Evaluated in float64: the exact-branch formula cancels
// catastrophically for small omega (terms ~ a / omega^2), so float32 evaluation (the
// original's) carries position noise up to ~1e-3 m; float64 keeps ours near exact.
//
// Linear (linear.py): the decoder output is the prediction itself (for the released
// state layouts, velocities): nothing is integrated, and the distribution is the
// decoder's Gaussian unchanged (Linear.integrate_distribution returns it as it is).
//
// Pure functions on caller buffers; no allocation (the matrix algebra is Eigen's, on
// fixed-size matrices only, which live on the stack).
#pragma once

#include <cmath>

#include "trajrt/prediction.h"

namespace trajrt {

// One decoder step's Gaussian in action space (one GMM component).
struct StepGaussian {
  float mu[2];
  float log_sigma[2];
  float corr;  // after tanh
};

// sigma = exp(log_sigma), with log_sigma capped at 40 (docs/robustness.md): exp would
// overflow to inf at 88.7 (and inf * 0 is NaN); trained models stay far below the cap,
// so no in-range result changes.
inline float step_sigma(float log_sigma) {
  constexpr float kMaxLogSigma = 40.f;
  return std::exp(log_sigma > kMaxLogSigma ? kMaxLogSigma : log_sigma);
}

// Covariance [[sx^2, r sx sy], [r sx sy, sy^2]] of a step Gaussian.
void step_covariance(const StepGaussian& g, float cov[4]);

// Positions [horizon][2] from velocities [horizon][2].
void integrate_single_integrator(const float p0[2], const float* velocities, int horizon, float dt, float* positions);

// Position Gaussians [horizon] from velocity Gaussians [horizon] (stride: floats between steps
// is sizeof(StepGaussian)); `mus` of the result equal integrate_single_integrator of the means.
void integrate_single_integrator_distribution(const float p0[2], const StepGaussian* steps, int horizon, float dt,
                                              Gaussian2* out);

// GMM2D's re-assembly of a covariance through (sigma, rho).
void reassemble_covariance(float cov[4]);

// Linear: predictions [horizon][2] are the decoder's outputs [horizon][2].
void integrate_linear(const float* outputs, int horizon, float* predictions);

// Linear: the decoder's Gaussians [horizon] as they are (covariance from sigma and rho).
void integrate_linear_distribution(const StepGaussian* steps, int horizon, Gaussian2* out);

struct UnicycleState {
  float x, y, phi, v;
};

// Initial state from the world position and velocity and the learned heading correction.
UnicycleState unicycle_initial_state(const float p0[2], const float v0[2], float heading_correction);

// Positions [horizon][2] from controls [horizon][2] = (omega, a).
void integrate_unicycle(UnicycleState s, const float* controls, int horizon, float dt, float* positions);

// Position Gaussians [horizon] from control Gaussians [horizon].
void integrate_unicycle_distribution(UnicycleState s, const StepGaussian* steps, int horizon, float dt, Gaussian2* out);

}  // namespace trajrt
