// Counter-seeded random streams for sampling.
//
// Every (seed, agent, sample) row gets its own stream, so what a row draws does
// not depend on how rows are split into tiles or between threads: sampling is
// reproducible for a given seed whatever the thread count. splitmix64 seeds a
// xoshiro256** generator; normals come from Box-Muller.
#pragma once

#include <cmath>
#include <cstdint>

namespace trajrt {

inline uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

class RowRandom {
 public:
  RowRandom() = default;
  RowRandom(uint64_t seed, uint64_t agent, uint64_t sample) {
    uint64_t sm = seed ^ (agent * 0xd1b54a32d192ed03ULL) ^ (sample * 0xabc98388fb8fac03ULL);
    for (auto& w : s_) w = splitmix64(sm);
  }

  uint64_t next() {
    const uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  // Two independent standard normals.
  void normal2(double& a, double& b) {
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    a = r * std::cos(6.283185307179586 * u2);
    b = r * std::sin(6.283185307179586 * u2);
  }

  // Index drawn from probabilities p[0..n) (summing to about 1).
  int categorical(const float* p, int n) {
    const double u = uniform();
    double acc = 0;
    int last_positive = 0;
    for (int i = 0; i < n; ++i) {
      if (p[i] <= 0.f) continue;
      acc += static_cast<double>(p[i]);
      last_positive = i;
      if (u < acc) return i;
    }
    return last_positive;  // rounding left u above the total
  }

  // One draw from each of `rows` rows of `n` probabilities (independent latents), as the
  // number sum_r k_r n^(rows-1-r): the joint latent mode, the first row slowest.
  int categorical_rows(const float* p, int rows, int n) {
    int c = 0;
    for (int r = 0; r < rows; ++r) c = c * n + categorical(p + r * n, n);
    return c;
  }

 private:
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4] = {1, 2, 3, 4};
};

}  // namespace trajrt
