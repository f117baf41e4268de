#include "kde.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace trajrt::eval {

double kde_log_pdf(const float* p, size_t n, double qx, double qy) {
  if (n < 2) return std::numeric_limits<double>::quiet_NaN();
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i) mx += p[2 * i], my += p[2 * i + 1];
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double cxx = 0, cxy = 0, cyy = 0;
  for (size_t i = 0; i < n; ++i) {
    const double dx = p[2 * i] - mx, dy = p[2 * i + 1] - my;
    cxx += dx * dx;
    cxy += dx * dy;
    cyy += dy * dy;
  }
  const double factor2 = std::pow(static_cast<double>(n), -2.0 / 6.0);
  const double scale = factor2 / static_cast<double>(n - 1);
  cxx *= scale;
  cxy *= scale;
  cyy *= scale;
  const double det = cxx * cyy - cxy * cxy;
  if (!(det > 0) || !std::isfinite(det)) return std::numeric_limits<double>::quiet_NaN();
  // Inverse covariance.
  const double ixx = cyy / det, ixy = -cxy / det, iyy = cxx / det;
  double m = -std::numeric_limits<double>::infinity();
  // Two passes (max, then sum) keep the log-sum-exp stable without a buffer.
  for (size_t i = 0; i < n; ++i) {
    const double dx = qx - p[2 * i], dy = qy - p[2 * i + 1];
    m = std::max(m, -0.5 * (ixx * dx * dx + 2 * ixy * dx * dy + iyy * dy * dy));
  }
  double s = 0;
  for (size_t i = 0; i < n; ++i) {
    const double dx = qx - p[2 * i], dy = qy - p[2 * i + 1];
    s += std::exp(-0.5 * (ixx * dx * dx + 2 * ixy * dx * dy + iyy * dy * dy) - m);
  }
  return m + std::log(s / static_cast<double>(n)) - std::log(2.0 * M_PI) - 0.5 * std::log(det);
}

}  // namespace trajrt::eval
