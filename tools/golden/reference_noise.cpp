#include "reference_noise.h"

#include <algorithm>
#include <cmath>

namespace trajrt::golden {
namespace {

// One step of unicycle.py in type T (float: the original; double: the exact reference),
// with the Jacobians F (4x4) and G (4x2) at the pre-step state.
template <class T>
void step(T s[4], T w_in, T a, T dt, T F[16], T G[8]) {
  const T x = s[0], y = s[1], phi = s[2], v = s[3];
  const bool small = std::fabs(w_in) <= T(1e-2);
  const T w = small ? T(1) : w_in;
  const T pw = phi + w * dt;
  const T ds = (std::sin(pw) - std::sin(phi)) / w;
  const T dc = (std::cos(pw) - std::cos(phi)) / w;
  for (int i = 0; i < 16; ++i) F[i] = (i % 5 == 0) ? T(1) : T(0);
  for (int i = 0; i < 8; ++i) G[i] = T(0);
  if (!small) {
    F[2] = v * dc - (a / w) * ds + (a / w) * std::cos(pw) * dt;
    F[3] = ds;
    F[6] = v * ds + (a / w) * dc + (a / w) * std::sin(pw) * dt;
    F[7] = -dc;
    G[0] = (v / w) * std::cos(pw) * dt - (v / w) * ds - (T(2) * a / (w * w)) * std::sin(pw) * dt -
           (T(2) * a / (w * w)) * dc + (a / w) * std::cos(pw) * dt * dt;
    G[1] = (T(1) / w) * dc + (T(1) / w) * std::sin(pw) * dt;
    G[2] = (v / w) * dc - (T(2) * a / (w * w)) * ds + (T(2) * a / (w * w)) * std::cos(pw) * dt +
           (v / w) * std::sin(pw) * dt + (a / w) * std::sin(pw) * dt * dt;
    G[3] = (T(1) / w) * ds - (T(1) / w) * std::cos(pw) * dt;
    G[4] = dt;
    G[7] = dt;
    s[0] = x + (a / w) * dc + v * ds + (a / w) * std::sin(pw) * dt;
    s[1] = y - v * dc + (a / w) * ds - (a / w) * std::cos(pw) * dt;
    s[2] = phi + w * dt;
  } else {
    F[2] = -v * std::sin(phi) * dt - (a * std::sin(phi) * dt * dt) / T(2);
    F[3] = std::cos(phi) * dt;
    F[6] = v * std::cos(phi) * dt + (a * std::cos(phi) * dt * dt) / T(2);
    F[7] = std::sin(phi) * dt;
    G[1] = (std::cos(phi) * dt * dt) / T(2);
    G[3] = (std::sin(phi) * dt * dt) / T(2);
    G[7] = dt;
    s[0] = x + v * std::cos(phi) * dt + (a / T(2)) * std::cos(phi) * dt * dt;
    s[1] = y + v * std::sin(phi) * dt + (a / T(2)) * std::sin(phi) * dt * dt;
  }
  s[3] = v + a * dt;
}

template <class T>
void integrate(const UnicycleStart& s0, const ControlGaussian* u, const float (*nudge)[2], int horizon, float dt,
               double* pos, double* cov) {
  T s[4] = {T(s0.x), T(s0.y), T(s0.phi), T(s0.v)};
  T P[16] = {};
  for (int k = 0; k < horizon; ++k) {
    T F[16], G[8];
    const T w = T(u[k].mu[0] * (1.f + nudge[k][0])), a = T(u[k].mu[1] * (1.f + nudge[k][1]));
    const T sx = std::exp(T(u[k].log_sigma[0])), sy = std::exp(T(u[k].log_sigma[1]));
    const T U[4] = {sx * sx, T(u[k].corr) * sx * sy, T(u[k].corr) * sx * sy, sy * sy};
    step<T>(s, w, a, T(dt), F, G);
    T FP[16], Pn[16], GU[8];
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        T acc = 0;
        for (int m = 0; m < 4; ++m) acc += F[i * 4 + m] * P[m * 4 + j];
        FP[i * 4 + j] = acc;
      }
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 2; ++j) GU[i * 2 + j] = G[i * 2] * U[j] + G[i * 2 + 1] * U[2 + j];
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        T acc = 0;
        for (int m = 0; m < 4; ++m) acc += FP[i * 4 + m] * F[j * 4 + m];
        Pn[i * 4 + j] = acc + GU[i * 2] * G[j * 2] + GU[i * 2 + 1] * G[j * 2 + 1];
      }
    std::copy(Pn, Pn + 16, P);
    pos[2 * k] = static_cast<double>(s[0]);
    pos[2 * k + 1] = static_cast<double>(s[1]);
    cov[4 * k] = static_cast<double>(P[0]);
    cov[4 * k + 1] = static_cast<double>(P[1]);
    cov[4 * k + 2] = static_cast<double>(P[4]);
    cov[4 * k + 3] = static_cast<double>(P[5]);
  }
}

}  // namespace

void unicycle_noise_envelope(const UnicycleStart& s, const ControlGaussian* controls, int horizon, float dt,
                             double* pos_noise, double* cov_noise) {
  constexpr int kMaxSteps = 128;
  horizon = std::min(horizon, kMaxSteps);
  float zero[kMaxSteps][2] = {};
  double exact_pos[2 * kMaxSteps], exact_cov[4 * kMaxSteps], pos[2 * kMaxSteps], cov[4 * kMaxSteps];
  integrate<double>(s, controls, zero, horizon, dt, exact_pos, exact_cov);
  std::fill(pos_noise, pos_noise + horizon, 0.0);
  std::fill(cov_noise, cov_noise + horizon, 0.0);
  // The replica on the controls as they are and nudged by +-1..2 float32 ulps (relative 6e-8).
  const float eps = 5.96e-8f;
  const float nudges[][2] = {{0, 0}, {eps, 0}, {-eps, 0}, {0, eps}, {0, -eps}, {2 * eps, -eps}, {-2 * eps, eps}, {eps, eps}};
  for (const auto& n : nudges) {
    float pattern[kMaxSteps][2];
    for (int k = 0; k < horizon; ++k) pattern[k][0] = n[0], pattern[k][1] = n[1];
    integrate<float>(s, controls, pattern, horizon, dt, pos, cov);
    for (int k = 0; k < horizon; ++k) {
      pos_noise[k] = std::max({pos_noise[k], std::fabs(pos[2 * k] - exact_pos[2 * k]),
                               std::fabs(pos[2 * k + 1] - exact_pos[2 * k + 1])});
      const double scale = std::max({std::fabs(exact_cov[4 * k]), std::fabs(exact_cov[4 * k + 3]), 1e-12});
      for (int m = 0; m < 4; ++m)
        cov_noise[k] = std::max(cov_noise[k], std::fabs(cov[4 * k + m] - exact_cov[4 * k + m]) / scale);
    }
  }
}

}  // namespace trajrt::golden
