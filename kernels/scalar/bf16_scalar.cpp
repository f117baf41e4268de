// Scalar emulation of the bf16 product, step for step as VDPBF16PS computes a lane
// (Intel SDM): acc += x[2p+1] * w[2p+1], then acc += x[2p] * w[2p], each sum rounded to
// fp32 (the product of two bf16 is exact in fp32), bf16 denormals read as zero (DAZ),
// fp32 denormal sums flushed to zero (FTZ).
#include "bf16_scalar.h"

#include <cfloat>
#include <cmath>

#include "trajrt/kernels/bf16.h"
#include "trajrt/kernels/kernel_table.h"

namespace trajrt::kernels::bf16_scalar {
namespace {

size_t even(size_t in) { return (in + 1) / 2 * 2; }

float daz(uint16_t h) {
  const float v = bf16_to_float(h);
  return std::fabs(v) < FLT_MIN ? 0.f : v;
}

float add_ftz(float acc, float a, float b) {
  const float s = acc + a * b;  // a * b is exact: one rounding, as the instruction's FMA
  return std::fabs(s) < FLT_MIN ? std::copysign(0.f, s) : s;
}

}  // namespace

size_t packed_words(size_t out, size_t in) { return out * even(in); }

void pack(const float* W, size_t out, size_t in, uint16_t* dst) {
  const size_t ie = even(in);
  for (size_t o = 0; o < out; ++o)
    for (size_t i = 0; i < ie; ++i) dst[o * ie + i] = i < in ? bf16_round(W[o * in + i]) : 0;
}

void linear(const float* x, size_t ldx, size_t rows, size_t in, const uint16_t* packed, const float* bias, size_t out,
            float* y, size_t ldy, bool accumulate) {
  const size_t ie = even(in);
  uint16_t xb[kMaxBf16Inner] = {};
  for (size_t r = 0; r < rows; ++r) {
    for (size_t i = 0; i < ie; ++i) xb[i] = i < in ? bf16_round_input(x[r * ldx + i]) : 0;
    float* yr = y + r * ldy;
    for (size_t o = 0; o < out; ++o) {
      const uint16_t* w = packed + o * ie;
      float acc = 0.f;
      for (size_t i = 0; i < ie; i += 2) {
        acc = add_ftz(acc, daz(xb[i + 1]), daz(w[i + 1]));
        acc = add_ftz(acc, daz(xb[i]), daz(w[i]));
      }
      if (bias) acc += bias[o];
      yr[o] = accumulate ? yr[o] + acc : acc;
    }
  }
}

}  // namespace trajrt::kernels::bf16_scalar
