#include "kde.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace trajrt::eval {
namespace {

Eigen::Vector2d point(const float* p, size_t i) {
  return {static_cast<double>(p[2 * i]), static_cast<double>(p[2 * i + 1])};
}

// The kernel covariance: the points' unbiased covariance times Scott's factor^2 = n^(-1/3).
Eigen::Matrix2d kernel_covariance(const float* p, size_t n) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < n; ++i) mean += point(p, i);
  mean /= static_cast<double>(n);
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d d = point(p, i) - mean;
    cov.noalias() += d * d.transpose();
  }
  const double factor2 = std::pow(static_cast<double>(n), -2.0 / 6.0);
  return cov * (factor2 / static_cast<double>(n - 1));
}

}  // namespace

double kde_log_pdf(const float* p, size_t n, double qx, double qy) {
  if (n < 2) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Matrix2d cov = kernel_covariance(p, n);
  // scipy's way: the Cholesky factor L of the covariance whitens each offset,
  // d^T cov^-1 d = |L^-1 d|^2, and log det cov = 2 sum log L_ii. A covariance that is not
  // positive definite (or not finite) has no factor: NaN, where scipy raises LinAlgError.
  const Eigen::LLT<Eigen::Matrix2d> llt(cov);
  if (llt.info() != Eigen::Success || !cov.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Matrix2d L = llt.matrixL();  // success: a positive diagonal
  const Eigen::Matrix2d whiten = L.triangularView<Eigen::Lower>().solve(Eigen::Matrix2d::Identity());
  const double log_det = 2.0 * (std::log(L(0, 0)) + std::log(L(1, 1)));
  const Eigen::Vector2d q(qx, qy);
  auto exponent = [&](size_t i) { return -0.5 * (whiten * (q - point(p, i))).squaredNorm(); };
  // Two passes (max, then sum) keep the log-sum-exp stable without a buffer.
  double m = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < n; ++i) m = std::max(m, exponent(i));
  double s = 0;
  for (size_t i = 0; i < n; ++i) s += std::exp(exponent(i) - m);
  return m + std::log(s / static_cast<double>(n)) - std::log(2.0 * M_PI) - 0.5 * log_det;
}

}  // namespace trajrt::eval
