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

// A product's input x as the bf16 kernels round it (VCVTNE2PS2BF16): an fp32 denormal
// reads as zero (keeping its sign), anything else as bf16_round. Only an fp32 denormal
// within a bf16 rounding step of FLT_MIN differs from bf16_round, which would round it up
// to the smallest normal bf16; the product reads every other denormal as zero anyway.
inline uint16_t bf16_round_input(float v) {
  uint32_t b;
  std::memcpy(&b, &v, sizeof b);
  if ((b & 0x7f800000u) == 0) return static_cast<uint16_t>((b >> 16) & 0x8000u);
  return bf16_round(v);
}

inline float bf16_to_float(uint16_t h) {
  const uint32_t b = static_cast<uint32_t>(h) << 16;
  float v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

}  // namespace
}  // namespace trajrt::kernels
