#include "dynamics.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace trajrt {

namespace {

// A covariance cov[4] (row-major [[xx, xy], [yx, yy]], Gaussian2's layout) seen as a matrix.
using CovMap = Eigen::Map<Eigen::Matrix<float, 2, 2, Eigen::RowMajor>>;

void store(const Eigen::Matrix2f& m, float cov[4]) { CovMap{cov} = m; }

Eigen::Matrix2f step_covariance_matrix(const StepGaussian& g) {
  const float sx = step_sigma(g.log_sigma[0]), sy = step_sigma(g.log_sigma[1]);
  const float xy = g.corr * sx * sy;  // one product for both off-diagonals: exactly symmetric
  return (Eigen::Matrix2f() << sx * sx, xy, xy, sy * sy).finished();
}

}  // namespace

void step_covariance(const StepGaussian& g, float cov[4]) { store(step_covariance_matrix(g), cov); }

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
  Eigen::Matrix2f sigma = Eigen::Matrix2f::Zero();
  const float dt2 = dt * dt;
  for (int k = 0; k < horizon; ++k) {
    sigma += dt2 * step_covariance_matrix(steps[k]);
    for (int d = 0; d < 2; ++d) {
      acc[d] += steps[k].mu[d];
      out[k].mu[d] = acc[d] * dt + p0[d];
    }
    store(sigma, out[k].cov);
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

using Jacobian = Eigen::Matrix4d;                     // d next state / d state
using ControlJacobian = Eigen::Matrix<double, 4, 2>;  // d next state / d (omega, a)

// One step of Unicycle.dynamic; also the Jacobians F (state) and G (control) at the
// pre-step state when requested.
State64 unicycle_step(const State64& s, double omega, double a, double dt, Jacobian* F, ControlJacobian* G) {
  const bool small = std::fabs(omega) <= 1e-2;
  const double w = small ? 1.0 : omega;  // the original substitutes 1 to keep the exact branch finite
  const double phi_w = s.phi + w * dt;
  const double dsin = (std::sin(phi_w) - std::sin(s.phi)) / w;
  const double dcos = (std::cos(phi_w) - std::cos(s.phi)) / w;
  const double sin_w = std::sin(phi_w), cos_w = std::cos(phi_w);
  const double sin_p = std::sin(s.phi), cos_p = std::cos(s.phi);
  if (F) {
    Jacobian& f = *F;
    ControlJacobian& g = *G;
    f.setIdentity();
    g.setZero();
    if (!small) {
      f(0, 2) = s.v * dcos - (a / w) * dsin + (a / w) * cos_w * dt;
      f(0, 3) = dsin;
      f(1, 2) = s.v * dsin + (a / w) * dcos + (a / w) * sin_w * dt;
      f(1, 3) = -dcos;
      g(0, 0) = (s.v / w) * cos_w * dt - (s.v / w) * dsin - (2 * a / (w * w)) * sin_w * dt - (2 * a / (w * w)) * dcos +
                (a / w) * cos_w * dt * dt;
      g(0, 1) = (1 / w) * dcos + (1 / w) * sin_w * dt;
      g(1, 0) = (s.v / w) * dcos - (2 * a / (w * w)) * dsin + (2 * a / (w * w)) * cos_w * dt + (s.v / w) * sin_w * dt +
                (a / w) * sin_w * dt * dt;
      g(1, 1) = (1 / w) * dsin - (1 / w) * cos_w * dt;
      g(2, 0) = dt;
      g(3, 1) = dt;
    } else {
      f(0, 2) = -s.v * sin_p * dt - (a * sin_p * dt * dt) / 2;
      f(0, 3) = cos_p * dt;
      f(1, 2) = s.v * cos_p * dt + (a * cos_p * dt * dt) / 2;
      f(1, 3) = sin_p * dt;
      g(0, 1) = (cos_p * dt * dt) / 2;
      g(1, 1) = (sin_p * dt * dt) / 2;
      g(3, 1) = dt;
    }
  }
  if (!small) {
    return {s.x + (a / w) * dcos + s.v * dsin + (a / w) * sin_w * dt,
            s.y - s.v * dcos + (a / w) * dsin - (a / w) * cos_w * dt, s.phi + w * dt, s.v + a * dt};
  }
  return {s.x + s.v * cos_p * dt + (a / 2) * cos_p * dt * dt, s.y + s.v * sin_p * dt + (a / 2) * sin_p * dt * dt, s.phi,
          s.v + a * dt};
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
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();  // state covariance, starts at 0
  for (int k = 0; k < horizon; ++k) {
    Jacobian F;
    ControlJacobian G;
    s = unicycle_step(s, steps[k].mu[0], steps[k].mu[1], dt, &F, &G);
    const Eigen::Matrix2d U = step_covariance_matrix(steps[k]).cast<double>();
    P = F * P * F.transpose() + G * U * G.transpose();  // fixed sizes: no allocation
    out[k].mu[0] = static_cast<float>(s.x);
    out[k].mu[1] = static_cast<float>(s.y);
    store(P.topLeftCorner<2, 2>().cast<float>(), out[k].cov);
    reassemble_covariance(out[k].cov);
  }
}

}  // namespace trajrt
