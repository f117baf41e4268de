// bf16 (bfloat16) rounding as the bf16 kernels define it, shared by their packers and
// the scalar twin so that every path rounds the same way: round to nearest, ties to
// even, on the float's bits; a NaN stays a (quiet) NaN, a finite value beyond the
// largest bf16 becomes an infinity. A bf16 is the upper 16 bits of a float.
//
// Internal linkage on purpose: this header is included by translation units compiled
// with AVX-512 flags, whose inline code must not be merged with other TUs' copies.
#pragma once

#include <cstdint>
#include <cstring>

namespace trajrt::kernels {
namespace {

inline uint16_t bf16_round(float v) {
  uint32_t b;
  std::memcpy(&b, &v, sizeof b);
  if ((b & 0x7fffffffu) > 0x7f800000u) return static_cast<uint16_t>((b >> 16) | 0x40u);
  return static_cast<uint16_t>((b + 0x7fffu + ((b >> 16) & 1u)) >> 16);
}

inline float bf16_to_float(uint16_t h) {
  const uint32_t b = static_cast<uint32_t>(h) << 16;
  float v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

}  // namespace
}  // namespace trajrt::kernels
