// Plain double-precision references of the ops (no kernels, no packing): what each op
// on each kernel path is compared with (the way ncnn's tests diff src/layer/lstm.cpp
// with its x86 version).
#pragma once

#include <cmath>
#include <vector>

namespace trajrt::testing {

using Doubles = std::vector<double>;

inline Doubles to_doubles(const std::vector<float>& v) { return Doubles(v.begin(), v.end()); }

// y[o] = b[o] + sum_i W[o, i] x[i], W [out, in].
inline Doubles linear_ref(const float* x, size_t in, const std::vector<float>& W, const float* b, size_t out) {
  Doubles y(out);
  for (size_t o = 0; o < out; ++o) {
    double acc = b ? b[o] : 0.0;
    for (size_t i = 0; i < in; ++i) acc += static_cast<double>(W[o * in + i]) * x[i];
    y[o] = acc;
  }
  return y;
}
inline Doubles linear_ref(const Doubles& x, const std::vector<float>& W, const std::vector<float>& b, size_t out) {
  Doubles y(out);
  const size_t in = x.size();
  for (size_t o = 0; o < out; ++o) {
    double acc = b.empty() ? 0.0 : b[o];
    for (size_t i = 0; i < in; ++i) acc += static_cast<double>(W[o * in + i]) * x[i];
    y[o] = acc;
  }
  return y;
}

inline double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

}  // namespace trajrt::testing
