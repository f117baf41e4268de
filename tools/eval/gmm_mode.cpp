#include "gmm_mode.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Core>

namespace trajrt::eval {
namespace {

constexpr double kStep = 0.01;

// torch.arange(start, end, 0.01) on float32 bounds: ceil((end - start) / step) points,
// each start + i * step computed in double and rounded to float32.
// The points are stored as float: that is what torch keeps, and a stored float is rounded
// for certain (an inline double -> float -> double round trip was not, under -O2).
struct Axis {
  double start = 0;
  size_t n = 0;
  std::vector<float> points;
  double at(size_t i) const { return static_cast<double>(points[i]); }
};

Axis make_axis(double lo, double hi) {
  Axis a;
  const float flo = static_cast<float>(lo), fhi = static_cast<float>(hi);
  a.start = flo;
  const double n = std::ceil((static_cast<double>(fhi) - static_cast<double>(flo)) / kStep);
  a.n = n > 0 ? static_cast<size_t>(n) : 0;
  a.points.resize(a.n);
  for (size_t i = 0; i < a.n; ++i) a.points[i] = static_cast<float>(a.start + kStep * static_cast<double>(i));
  return a;
}

// One component, ready for GMM2D.log_prob: mean and sigmas as vectors, the clamped 1 - rho^2,
// the log normaliser, and `decay`, a lower bound of the smallest eigenvalue of its quadratic form.
struct Prepared {
  double log_w;
  Eigen::Vector2d mu, sigma;
  double rho, one_minus_rho2, log_norm, decay;
};

Prepared prepare(const MixtureComponent2& c, double log_total) {
  Prepared p;
  p.log_w = c.log_weight - log_total;
  p.mu = Eigen::Vector2d(c.mu[0], c.mu[1]);
  p.sigma = Eigen::Vector2d(std::exp(c.log_sigma[0]), std::exp(c.log_sigma[1]));  // libm's exp, as before
  p.rho = c.corr;
  p.one_minus_rho2 = std::clamp(1.0 - c.corr * c.corr, 1e-5, 1.0);
  p.log_norm =
      -(2.0 * std::log(2.0 * M_PI) + std::log(p.one_minus_rho2) + 2.0 * (c.log_sigma[0] + c.log_sigma[1])) / 2.0;
  // In Euclidean units the form is at least (1 - |rho|) / c / max(sigma)^2 times the squared
  // distance: a closed-form bound, safe under rounding where a computed eigenvalue is not.
  const double smax = p.sigma.maxCoeff();
  p.decay = (1.0 - std::fabs(p.rho)) / p.one_minus_rho2 / (smax * smax);
  return p;
}

// GMM2D.log_prob's z = |dx / sigma|^2 - 2 rho prod(dx) / prod(sigma).
double component_log_p(const Prepared& p, const Eigen::Vector2d& at) {
  const Eigen::Vector2d d = at - p.mu;
  const double q = d.cwiseQuotient(p.sigma).squaredNorm() - 2.0 * p.rho * d.prod() / p.sigma.prod();
  return p.log_norm - q / p.one_minus_rho2 / 2.0;
}

double mixture_log_p(const Prepared* ps, size_t n, double x, double y) {
  double m = -std::numeric_limits<double>::infinity();
  double terms[64];
  double* t = n <= 64 ? terms : nullptr;
  std::vector<double> heap;
  if (!t) {
    heap.resize(n);
    t = heap.data();
  }
  const Eigen::Vector2d at(x, y);
  for (size_t k = 0; k < n; ++k) m = std::max(m, t[k] = ps[k].log_w + component_log_p(ps[k], at));
  double s = 0;
  for (size_t k = 0; k < n; ++k) s += std::exp(t[k] - m);
  return m + std::log(s);
}

bool setup(const MixtureComponent2* c, size_t n, Axis& ax, Axis& ay, std::vector<Prepared>& ps) {
  if (n == 0) return false;
  double xmin = c[0].mu[0], xmax = xmin, ymin = c[0].mu[1], ymax = ymin;
  double lmax = -std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < n; ++k) {
    xmin = std::min(xmin, c[k].mu[0]);
    xmax = std::max(xmax, c[k].mu[0]);
    ymin = std::min(ymin, c[k].mu[1]);
    ymax = std::max(ymax, c[k].mu[1]);
    lmax = std::max(lmax, c[k].log_weight);
  }
  double total = 0;
  for (size_t k = 0; k < n; ++k) total += std::exp(c[k].log_weight - lmax);
  const double log_total = lmax + std::log(total);
  ax = make_axis(xmin, xmax);
  ay = make_axis(ymin, ymax);
  if (ax.n == 0 || ay.n == 0) return false;
  ps.resize(n);
  for (size_t k = 0; k < n; ++k) ps[k] = prepare(c[k], log_total);
  return true;
}

}  // namespace

double gmm_log_prob(const MixtureComponent2* components, size_t n, double x, double y) {
  std::vector<Prepared> ps(n);
  double lmax = -std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < n; ++k) lmax = std::max(lmax, components[k].log_weight);
  double total = 0;
  for (size_t k = 0; k < n; ++k) total += std::exp(components[k].log_weight - lmax);
  for (size_t k = 0; k < n; ++k) ps[k] = prepare(components[k], lmax + std::log(total));
  return mixture_log_p(ps.data(), n, x, y);
}

bool gmm_grid_mode_exhaustive(const MixtureComponent2* components, size_t n, double mode[2]) {
  Axis ax, ay;
  std::vector<Prepared> ps;
  if (!setup(components, n, ax, ay, ps)) return false;
  double best = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < ax.n; ++i)
    for (size_t j = 0; j < ay.n; ++j) {
      const double v = mixture_log_p(ps.data(), n, ax.at(i), ay.at(j));
      if (v > best) {
        best = v;
        mode[0] = ax.at(i);
        mode[1] = ay.at(j);
      }
    }
  return true;
}

bool gmm_grid_mode(const MixtureComponent2* components, size_t n, double mode[2], std::vector<double>* scratch) {
  Axis ax, ay;
  std::vector<Prepared> ps;
  if (!setup(components, n, ax, ay, ps)) return false;
  constexpr size_t B = 8;  // block side in grid points
  const size_t bx = (ax.n + B - 1) / B, by = (ay.n + B - 1) / B;

  // Best value so far: the grid points nearest each component mean (exact values).
  double best = -std::numeric_limits<double>::infinity();
  size_t best_i = 0, best_j = 0;
  auto consider = [&](size_t i, size_t j) {
    const double v = mixture_log_p(ps.data(), n, ax.at(i), ay.at(j));
    if (v > best || (v == best && (i < best_i || (i == best_i && j < best_j)))) {
      best = v;
      best_i = i;
      best_j = j;
    }
  };
  for (size_t k = 0; k < n; ++k) {
    const double fi = (ps[k].mu[0] - ax.start) / kStep, fj = (ps[k].mu[1] - ay.start) / kStep;
    const size_t i = static_cast<size_t>(std::clamp(std::floor(fi), 0.0, static_cast<double>(ax.n - 1)));
    const size_t j = static_cast<size_t>(std::clamp(std::floor(fj), 0.0, static_cast<double>(ay.n - 1)));
    consider(i, j);
  }

  // Upper bound of the mixture log-density over each block.
  std::vector<double> local;
  std::vector<double>& bounds = scratch ? *scratch : local;
  bounds.resize(bx * by);
  for (size_t b = 0; b < bx * by; ++b) {
    const size_t i0 = (b / by) * B, j0 = (b % by) * B;
    const size_t i1 = std::min(i0 + B, ax.n) - 1, j1 = std::min(j0 + B, ay.n) - 1;
    const Eigen::Vector2d lo(ax.at(i0), ay.at(j0)), hi(ax.at(i1), ay.at(j1));
    double m = -std::numeric_limits<double>::infinity(), terms[64];
    const size_t nk = std::min<size_t>(n, 64);
    for (size_t k = 0; k < nk; ++k) {
      // Squared distance from the mean to the block: to its nearest point, the clamped mean.
      const double dist2 = (ps[k].mu.cwiseMax(lo).cwiseMin(hi) - ps[k].mu).squaredNorm();
      m = std::max(m, terms[k] = ps[k].log_w + ps[k].log_norm - 0.5 * ps[k].decay * dist2);
    }
    double s = 0;
    for (size_t k = 0; k < nk; ++k) s += std::exp(terms[k] - m);
    // Safety margin for rounding in the bound itself; n > 64 never prunes.
    bounds[b] = n <= 64 ? m + std::log(s) + 1e-9 : std::numeric_limits<double>::infinity();
  }
  // Visit blocks from the most promising; stop once no bound can reach the best.
  std::vector<size_t> order(bx * by);
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return bounds[a] > bounds[b]; });
  for (size_t b : order) {
    if (bounds[b] < best) break;
    const size_t i0 = (b / by) * B, j0 = (b % by) * B;
    for (size_t i = i0; i < std::min(i0 + B, ax.n); ++i)
      for (size_t j = j0; j < std::min(j0 + B, ay.n); ++j) consider(i, j);
  }
  mode[0] = ax.at(best_i);
  mode[1] = ay.at(best_j);
  return true;
}

}  // namespace trajrt::eval
