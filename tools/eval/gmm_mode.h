// The mode of a 2D Gaussian mixture exactly as Trajectron++'s GMM2D.mode()
// defines it: the point of highest mixture log-density on the grid
//   x_i = x_min + 0.01 i  for x_i < x_max,   y_j = y_min + 0.01 j  for y_j < y_max
// (torch.arange over [min, max) of the component means, each axis), the first
// point in (i, j) row-major order on ties.
//
// The original evaluates every grid point, which dominates its evaluation time.
// This finds the same point with branch and bound: the grid is cut into blocks,
// each block gets an upper bound of the mixture density (each component's peak
// scaled by its smallest-eigenvalue decay over the block's distance to the
// mean), and only blocks whose bound reaches the best value found so far are
// evaluated. A pruned block cannot hold a point at or above the best, so the
// argmax (and its tie order) is unchanged.
//
// Allocation: none beyond the caller's scratch. Thread-safe (pure function).
#pragma once

#include <cstddef>
#include <vector>

namespace trajrt::eval {

struct MixtureComponent2 {
  double log_weight;  // normalized or not: only differences matter
  double mu[2];
  double log_sigma[2];
  double corr;
};

// Returns false for an empty grid (all means equal on an axis), leaving `mode` unset.
// `block_scratch` is reused between calls to avoid allocation in loops.
bool gmm_grid_mode(const MixtureComponent2* components, size_t n, double mode[2],
                   std::vector<double>* block_scratch = nullptr);

// The same, evaluating every grid point (the reference the test compares against).
bool gmm_grid_mode_exhaustive(const MixtureComponent2* components, size_t n, double mode[2]);

// Mixture log-density at (x, y) with GMM2D.log_prob's formula (1 - rho^2 clamped to [1e-5, 1]).
double gmm_log_prob(const MixtureComponent2* components, size_t n, double x, double y);

}  // namespace trajrt::eval
