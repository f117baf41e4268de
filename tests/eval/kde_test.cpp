// kde_log_pdf follows scipy.stats.gaussian_kde (Scott's rule).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "kde.h"

namespace trajrt::eval {
namespace {

TEST(Kde, StandardNormalSampleGivesTheSmoothedDensity) {
  // For n draws from N(0, I) the KDE at the origin approaches N(0; 0, (1 + h^2) I), h^2 = n^(-1/3).
  std::mt19937 rng(3);
  std::normal_distribution<float> nd(0.f, 1.f);
  const size_t n = 20000;
  std::vector<float> p(2 * n);
  for (auto& v : p) v = nd(rng);
  const double h2 = std::pow(static_cast<double>(n), -1.0 / 3.0);
  const double expected = -std::log(2 * M_PI * (1 + h2));
  EXPECT_NEAR(kde_log_pdf(p.data(), n, 0.0, 0.0), expected, 0.03);
  EXPECT_NEAR(kde_log_pdf(p.data(), n, 1.0, -0.5), expected - 0.5 * (1.25) / (1 + h2), 0.05);
}

TEST(Kde, ThreePointsByHand) {
  // Points (0,0), (1,0), (0,1): cov = [[1/3, -1/6], [-1/6, 1/3]], factor^2 = 3^(-1/3).
  const float p[6] = {0, 0, 1, 0, 0, 1};
  const double f2 = std::pow(3.0, -1.0 / 3.0);
  const double a = f2 / 3, b = -f2 / 6, det = a * a - b * b;
  auto kernel = [&](double dx, double dy) {
    const double q = (a * dx * dx - 2 * b * dx * dy + a * dy * dy) / det;
    return std::exp(-0.5 * q) / (2 * M_PI * std::sqrt(det));
  };
  const double x = 0.3, y = 0.2;
  const double expected = std::log((kernel(x, y) + kernel(x - 1, y) + kernel(x, y - 1)) / 3);
  EXPECT_NEAR(kde_log_pdf(p, 3, x, y), expected, 1e-12);
}

TEST(Kde, SingularSampleIsNan) {
  const float p[6] = {1, 1, 1, 1, 1, 1};
  EXPECT_TRUE(std::isnan(kde_log_pdf(p, 3, 0, 0)));
}

}  // namespace
}  // namespace trajrt::eval
