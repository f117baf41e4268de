// Gaussian kernel density estimate in 2D as scipy.stats.gaussian_kde with
// Scott's rule: bandwidth factor n^(-1/6), kernel covariance = the samples'
// unbiased covariance times factor^2, equal weights.
#pragma once

#include <cstddef>

namespace trajrt::eval {

// log of the KDE density of `n` points (x, y interleaved) at (qx, qy). Returns NaN
// when the sample covariance is singular (scipy raises LinAlgError there).
double kde_log_pdf(const float* points, size_t n, double qx, double qy);

}  // namespace trajrt::eval
