#include "dynamics.h"

#include <algorithm>
#include <cmath>

namespace trajrt {

void step_covariance(const StepGaussian& g, float cov[4]) {
  const float sx = step_sigma(g.log_sigma[0]), sy = step_sigma(g.log_sigma[1]);
  cov[0] = sx * sx;
  cov[1] = cov[2] = g.corr * sx * sy;
  cov[3] = sy * sy;
}

void integrate_single_integrator(const float p0[2], const float* velocities, int horizon, float dt, float* positions) {
  float acc[2] = {0.f, 0.f};
  for (int k = 0; k < horizon; ++k) {
    for (int d = 0; d < 2; ++d) {
      acc[d] += velocities[2 * k + d];
      positions[2 * k + d] = acc[d] * dt + p0[d];
    }
  }
}

void reassemble_covariance(float cov[4]) {
  const float s1 = std::sqrt(std::max(cov[0], 1e-8f));
  const float s2 = std::sqrt(std::max(cov[3], 1e-8f));
  const float rho = cov[1] / (s1 * s2);
  cov[0] = s1 * s1;
  cov[1] = cov[2] = rho * s1 * s2;
  cov[3] = s2 * s2;
}

void integrate_single_integrator_distribution(const float p0[2], const StepGaussian* steps, int horizon, float dt,
                                              Gaussian2* out) {
  float acc[2] = {0.f, 0.f};
  float sigma[4] = {0.f, 0.f, 0.f, 0.f};
  const float dt2 = dt * dt;
  for (int k = 0; k < horizon; ++k) {
    float v[4];
    step_covariance(steps[k], v);
    for (int i = 0; i < 4; ++i) sigma[i] = sigma[i] + dt2 * v[i];
    for (int d = 0; d < 2; ++d) {
      acc[d] += steps[k].mu[d];
      out[k].mu[d] = acc[d] * dt + p0[d];
    }
    std::copy(sigma, sigma + 4, out[k].cov);
    reassemble_covariance(out[k].cov);
  }
}

void integrate_linear(const float* outputs, int horizon, float* predictions) {
  std::copy(outputs, outputs + 2 * horizon, predictions);
}

void integrate_linear_distribution(const StepGaussian* steps, int horizon, Gaussian2* out) {
  for (int k = 0; k < horizon; ++k) {
    out[k].mu[0] = steps[k].mu[0];
    out[k].mu[1] = steps[k].mu[1];
    step_covariance(steps[k], out[k].cov);
  }
}

UnicycleState unicycle_initial_state(const float p0[2], const float v0[2], float heading_correction) {
  return {p0[0], p0[1], std::atan2(v0[1], v0[0]) + heading_correction, std::sqrt(v0[0] * v0[0] + v0[1] * v0[1])};
}

namespace {

struct State64 {
  double x, y, phi, v;
};

// One step of Unicycle.dynamic; also the Jacobians F (4x4, state) and G (4x2, control)
// at the pre-step state when requested.
State64 unicycle_step(const State64& s, double omega, double a, double dt, double* F, double* G) {
  const bool small = std::fabs(omega) <= 1e-2;
  const double w = small ? 1.0 : omega;  // the original substitutes 1 to keep the exact branch finite
  const double phi_w = s.phi + w * dt;
  const double dsin = (std::sin(phi_w) - std::sin(s.phi)) / w;
  const double dcos = (std::cos(phi_w) - std::cos(s.phi)) / w;
  const double sin_w = std::sin(phi_w), cos_w = std::cos(phi_w);
  const double sin_p = std::sin(s.phi), cos_p = std::cos(s.phi);
  if (F) {
    for (int i = 0; i < 16; ++i) F[i] = (i % 5 == 0) ? 1.0 : 0.0;
    for (int i = 0; i < 8; ++i) G[i] = 0.0;
    if (!small) {
      F[0 * 4 + 2] = s.v * dcos - (a / w) * dsin + (a / w) * cos_w * dt;
      F[0 * 4 + 3] = dsin;
      F[1 * 4 + 2] = s.v * dsin + (a / w) * dcos + (a / w) * sin_w * dt;
      F[1 * 4 + 3] = -dcos;
      G[0 * 2 + 0] = (s.v / w) * cos_w * dt - (s.v / w) * dsin - (2 * a / (w * w)) * sin_w * dt -
                     (2 * a / (w * w)) * dcos + (a / w) * cos_w * dt * dt;
      G[0 * 2 + 1] = (1 / w) * dcos + (1 / w) * sin_w * dt;
      G[1 * 2 + 0] = (s.v / w) * dcos - (2 * a / (w * w)) * dsin + (2 * a / (w * w)) * cos_w * dt +
                     (s.v / w) * sin_w * dt + (a / w) * sin_w * dt * dt;
      G[1 * 2 + 1] = (1 / w) * dsin - (1 / w) * cos_w * dt;
      G[2 * 2 + 0] = dt;
      G[3 * 2 + 1] = dt;
    } else {
      F[0 * 4 + 2] = -s.v * sin_p * dt - (a * sin_p * dt * dt) / 2;
      F[0 * 4 + 3] = cos_p * dt;
      F[1 * 4 + 2] = s.v * cos_p * dt + (a * cos_p * dt * dt) / 2;
      F[1 * 4 + 3] = sin_p * dt;
      G[0 * 2 + 1] = (cos_p * dt * dt) / 2;
      G[1 * 2 + 1] = (sin_p * dt * dt) / 2;
      G[3 * 2 + 1] = dt;
    }
  }
  if (!small) {
    return {s.x + (a / w) * dcos + s.v * dsin + (a / w) * sin_w * dt,
            s.y - s.v * dcos + (a / w) * dsin - (a / w) * cos_w * dt, s.phi + w * dt, s.v + a * dt};
  }
  return {s.x + s.v * cos_p * dt + (a / 2) * cos_p * dt * dt, s.y + s.v * sin_p * dt + (a / 2) * sin_p * dt * dt,
          s.phi, s.v + a * dt};
}

}  // namespace

void integrate_unicycle(UnicycleState start, const float* controls, int horizon, float dt, float* positions) {
  State64 s{start.x, start.y, start.phi, start.v};
  for (int k = 0; k < horizon; ++k) {
    s = unicycle_step(s, controls[2 * k], controls[2 * k + 1], dt, nullptr, nullptr);
    positions[2 * k] = static_cast<float>(s.x);
    positions[2 * k + 1] = static_cast<float>(s.y);
  }
}

void integrate_unicycle_distribution(UnicycleState start, const StepGaussian* steps, int horizon, float dt,
                                     Gaussian2* out) {
  State64 s{start.x, start.y, start.phi, start.v};
  double P[16] = {0};  // state covariance, starts at 0
  for (int k = 0; k < horizon; ++k) {
    double F[16], G[8], U[4];
    const State64 next = unicycle_step(s, steps[k].mu[0], steps[k].mu[1], dt, F, G);
    float Uf[4];
    step_covariance(steps[k], Uf);
    for (int i = 0; i < 4; ++i) U[i] = Uf[i];
    double FP[16], GU[8], Pn[16];
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        double acc = 0.0;
        for (int m = 0; m < 4; ++m) acc += F[i * 4 + m] * P[m * 4 + j];
        FP[i * 4 + j] = acc;
      }
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 2; ++j) GU[i * 2 + j] = G[i * 2 + 0] * U[0 * 2 + j] + G[i * 2 + 1] * U[1 * 2 + j];
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        double acc = 0.0;
        for (int m = 0; m < 4; ++m) acc += FP[i * 4 + m] * F[j * 4 + m];
        Pn[i * 4 + j] = acc + GU[i * 2 + 0] * G[j * 2 + 0] + GU[i * 2 + 1] * G[j * 2 + 1];
      }
    std::copy(Pn, Pn + 16, P);
    s = next;
    out[k].mu[0] = static_cast<float>(s.x);
    out[k].mu[1] = static_cast<float>(s.y);
    out[k].cov[0] = static_cast<float>(P[0]);
    out[k].cov[1] = static_cast<float>(P[1]);
    out[k].cov[2] = static_cast<float>(P[4]);
    out[k].cov[3] = static_cast<float>(P[5]);
    reassemble_covariance(out[k].cov);
  }
}

}  // namespace trajrt
