// The branch-and-bound grid mode finds exactly the grid point the exhaustive
// search (GMM2D.mode()) finds, on random mixtures shaped like the decoder's.
#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <random>

#include "gmm_mode.h"

namespace trajrt::eval {
namespace {

std::vector<MixtureComponent2> random_mixture(std::mt19937& rng, size_t n, double spread, double sigma) {
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<MixtureComponent2> c(n);
  for (auto& k : c) {
    k.log_weight = 2.0 * nd(rng);
    k.mu[0] = -1.3 + spread * nd(rng);
    k.mu[1] = 0.4 + spread * nd(rng);
    k.log_sigma[0] = std::log(sigma) + 0.5 * nd(rng);
    k.log_sigma[1] = std::log(sigma) + 0.5 * nd(rng);
    k.corr = 0.95 * u(rng);
  }
  return c;
}

TEST(GmmGridMode, BranchAndBoundEqualsExhaustive) {
  std::mt19937 rng(7);
  std::vector<double> scratch;
  int compared = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const size_t n = 1 + trial % 25;
    const double spread = 0.05 + 0.3 * (trial % 7) / 6.0, sigma = 0.02 + 0.4 * (trial % 5) / 4.0;
    auto c = random_mixture(rng, n, spread, sigma);
    double fast[2], slow[2];
    const bool a = gmm_grid_mode(c.data(), c.size(), fast, &scratch);
    const bool b = gmm_grid_mode_exhaustive(c.data(), c.size(), slow);
    ASSERT_EQ(a, b);
    if (!a) continue;
    EXPECT_EQ(fast[0], slow[0]) << "trial " << trial << std::setprecision(17) << " " << fast[0] - slow[0] << " "
                                << fast[1] - slow[1];
    EXPECT_EQ(fast[1], slow[1]) << "trial " << trial;
    ++compared;
  }
  EXPECT_GT(compared, 350);
}

TEST(GmmGridMode, GridFollowsTorchArange) {
  // Two components with means 0.0625 apart (exact in float32): the grid is
  // {x_min, x_min + 0.01, ...} < x_max, 7 points up to 0.06; the mode is the grid point
  // closest to the heavier component.
  MixtureComponent2 c[2] = {{std::log(0.9), {0.0, 0.0}, {std::log(0.02), std::log(0.02)}, 0.0},
                            {std::log(0.1), {0.0625, 0.0625}, {std::log(0.02), std::log(0.02)}, 0.0}};
  double m[2];
  ASSERT_TRUE(gmm_grid_mode(c, 2, m));
  EXPECT_NEAR(m[0], 0.0, 1e-7);
  EXPECT_NEAR(m[1], 0.0, 1e-7);
  c[0].log_weight = std::log(0.1);
  c[1].log_weight = std::log(0.9);
  ASSERT_TRUE(gmm_grid_mode(c, 2, m));
  EXPECT_NEAR(m[0], 0.06, 1e-6);  // 0.0625 itself is not on the grid [0, 0.0625)
  EXPECT_NEAR(m[1], 0.06, 1e-6);
  MixtureComponent2 same[2] = {c[0], c[0]};
  EXPECT_FALSE(gmm_grid_mode(same, 2, m));  // empty grid
}

}  // namespace
}  // namespace trajrt::eval
