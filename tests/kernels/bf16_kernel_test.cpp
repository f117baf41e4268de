// The bf16 product (KernelTable::linear_packed_bf16): every path that has it against
// the scalar twin, bit for bit, at row counts and sizes below, at and above the vector
// and register-block widths; the rounding itself against hand-worked cases; and the
// twin against an fp32 product of the rounded operands (so the twin is not merely
// consistent with itself).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "trajrt/kernels/bf16.h"
#include "trajrt/kernels/kernel_table.h"

namespace trajrt::kernels {
namespace {

std::vector<float> random_vec(std::mt19937& rng, size_t n, float scale) {
  std::uniform_real_distribution<float> u(-scale, scale);
  std::vector<float> v(n);
  for (auto& x : v) x = u(rng);
  return v;
}

uint32_t bits(float v) {
  uint32_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

float from_bits(uint32_t b) {
  float v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

TEST(Bf16Round, NearestEvenAndSpecials) {
  EXPECT_EQ(bf16_round(1.f), 0x3f80);
  EXPECT_EQ(bf16_round(from_bits(0x3f808000u)), 0x3f80);  // tie, even below
  EXPECT_EQ(bf16_round(from_bits(0x3f818000u)), 0x3f82);  // tie, even above
  EXPECT_EQ(bf16_round(from_bits(0x3f808001u)), 0x3f81);  // just above the tie
  EXPECT_EQ(bf16_round(-2.f), 0xc000);
  EXPECT_EQ(bf16_round(std::numeric_limits<float>::infinity()), 0x7f80);
  EXPECT_EQ(bf16_round(std::numeric_limits<float>::max()), 0x7f80);  // rounds past the largest bf16
  EXPECT_TRUE(std::isnan(bf16_to_float(bf16_round(std::numeric_limits<float>::quiet_NaN()))));
  EXPECT_TRUE(std::isnan(bf16_to_float(bf16_round(from_bits(0x7f800001u)))));  // a NaN whose low bits only are set
  EXPECT_EQ(bf16_to_float(0x3f80), 1.f);
}

TEST(Bf16Round, InputDenormalsReadAsZero) {
  EXPECT_EQ(bf16_round_input(from_bits(0x007fffffu)), 0x0000);  // bf16_round: 0x0080, the smallest normal
  EXPECT_EQ(bf16_round(from_bits(0x007fffffu)), 0x0080);
  EXPECT_EQ(bf16_round_input(from_bits(0x807f9000u)), 0x8000);  // the sign kept
  EXPECT_EQ(bf16_round_input(from_bits(0x00000001u)), 0x0000);
  EXPECT_EQ(bf16_round_input(from_bits(0x00800000u)), 0x0080);  // FLT_MIN itself is normal
  EXPECT_EQ(bf16_round_input(1.f), 0x3f80);
  EXPECT_TRUE(std::isnan(bf16_to_float(bf16_round_input(std::numeric_limits<float>::quiet_NaN()))));
}

std::vector<const KernelTable*> bf16_paths() {
  size_t n = 0;
  const KernelTable* const* all = available_kernels(&n);
  std::vector<const KernelTable*> v;
  for (size_t i = 0; i < n; ++i)
    if (all[i]->linear_packed_bf16) v.push_back(all[i]);
  return v;
}

TEST(Bf16Kernel, ScalarHasTheTwinSimdPathsHaveItOnlyWithTheirOwnKernel) {
  const KernelTable& s = scalar_kernels();
  ASSERT_NE(s.linear_packed_bf16, nullptr);
  size_t n = 0;
  const KernelTable* const* all = available_kernels(&n);
  for (size_t i = 0; i < n; ++i) {
    if (all[i] == &s) continue;
    EXPECT_NE(all[i]->linear_packed_bf16, s.linear_packed_bf16) << all[i]->name;
  }
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512bf16") && __builtin_cpu_supports("avx512bw")) {
    EXPECT_NE(select_kernels("avx512")->linear_packed_bf16, nullptr);
  }
}

TEST(Bf16Kernel, EveryPathMatchesTheScalarTwinBitForBit) {
  const KernelTable& ref = scalar_kernels();
  std::mt19937 rng(5);
  for (const KernelTable* k : bf16_paths()) {
    for (size_t rows : {1, 2, 5, 6, 7, 12, 13, 31}) {
      for (size_t in : {1, 2, 3, 15, 16, 17, 31, 32, 33, 128}) {
        for (size_t out : {1, 15, 16, 17, 63, 64, 65, 384}) {
          const size_t ldx = in + 3, ldy = out + 5;
          auto x = random_vec(rng, rows * ldx, 2.f), W = random_vec(rng, out * in, 0.3f), b = random_vec(rng, out, 1.f);
          std::vector<uint16_t> pk(k->packed_bf16_words(out, in)), pr(ref.packed_bf16_words(out, in));
          k->pack_linear_bf16(W.data(), out, in, pk.data());
          ref.pack_linear_bf16(W.data(), out, in, pr.data());
          for (bool accumulate : {false, true})
            for (bool bias : {false, true}) {
              auto y0 = random_vec(rng, rows * ldy, 1.f), y1 = y0;
              k->linear_packed_bf16(x.data(), ldx, rows, in, pk.data(), bias ? b.data() : nullptr, out, y1.data(), ldy,
                                    accumulate);
              ref.linear_packed_bf16(x.data(), ldx, rows, in, pr.data(), bias ? b.data() : nullptr, out, y0.data(), ldy,
                                     accumulate);
              for (size_t i = 0; i < y0.size(); ++i)
                ASSERT_EQ(bits(y0[i]), bits(y1[i])) << k->name << " rows " << rows << " in " << in << " out " << out
                                                    << " acc " << accumulate << " bias " << bias << " at " << i;
            }
        }
      }
    }
  }
}

// x with fp32 denormals (those next to FLT_MIN round up to a normal bf16 under bf16_round),
// zeros, infinities and a NaN: every path as the twin, bit for bit (VCVTNE2PS2BF16 reads
// the denormals as zero).
TEST(Bf16Kernel, EveryPathMatchesTheTwinOnDenormalsAndSpecials) {
  const KernelTable& ref = scalar_kernels();
  std::mt19937 rng(9);
  const float specials[] = {from_bits(0x007fffffu),
                            from_bits(0x807f8000u),
                            from_bits(0x00000001u),
                            from_bits(0x00400000u),
                            0.f,
                            -0.f,
                            from_bits(0x00800000u),
                            std::numeric_limits<float>::infinity(),
                            std::numeric_limits<float>::quiet_NaN()};
  for (const KernelTable* k : bf16_paths())
    for (size_t in : {5, 16, 33, 128}) {
      const size_t rows = 7, out = 65;
      auto x = random_vec(rng, rows * in, 2.f), W = random_vec(rng, out * in, 0.3f);
      for (size_t i = 0; i < in; ++i) W[i] = 1e30f;  // output 0 shows a denormal read as FLT_MIN (1e-8, not 0)
      for (size_t i = 0; i < x.size(); ++i)
        if (i % 3 == 0) x[i] = specials[(i / 3) % (sizeof specials / sizeof specials[0] - 2)];  // no inf/NaN yet
      x[rows * in - 1] = specials[7 + in % 2];             // one row with an infinity or a NaN
      for (size_t i = 0; i < in; ++i) x[i] = specials[0];  // row 0: only denormals next to FLT_MIN
      std::vector<uint16_t> pk(k->packed_bf16_words(out, in)), pr(ref.packed_bf16_words(out, in));
      k->pack_linear_bf16(W.data(), out, in, pk.data());
      ref.pack_linear_bf16(W.data(), out, in, pr.data());
      std::vector<float> y0(rows * out), y1(rows * out);
      k->linear_packed_bf16(x.data(), in, rows, in, pk.data(), nullptr, out, y1.data(), out, false);
      ref.linear_packed_bf16(x.data(), in, rows, in, pr.data(), nullptr, out, y0.data(), out, false);
      for (size_t i = 0; i < y0.size(); ++i)
        ASSERT_EQ(bits(y0[i]), bits(y1[i])) << k->name << " in " << in << " at " << i;
    }
}

TEST(Bf16Kernel, TwinIsTheProductOfTheRoundedOperands) {
  // Against a double product of bf16-rounded x and W: the sums differ only by fp32
  // rounding of the accumulation, far below bf16's own error.
  const KernelTable& k = scalar_kernels();
  std::mt19937 rng(9);
  const size_t rows = 7, in = 129, out = 65;
  auto x = random_vec(rng, rows * in, 2.f), W = random_vec(rng, out * in, 0.3f);
  std::vector<uint16_t> p(k.packed_bf16_words(out, in));
  k.pack_linear_bf16(W.data(), out, in, p.data());
  std::vector<float> y(rows * out);
  k.linear_packed_bf16(x.data(), in, rows, in, p.data(), nullptr, out, y.data(), out, false);
  for (size_t r = 0; r < rows; ++r)
    for (size_t o = 0; o < out; ++o) {
      double want = 0, mag = 0;
      for (size_t i = 0; i < in; ++i) {
        const double t = double(bf16_to_float(bf16_round(x[r * in + i]))) * bf16_to_float(bf16_round(W[o * in + i]));
        want += t, mag += std::fabs(t);
      }
      EXPECT_NEAR(y[r * out + o], want, 1e-6 * mag) << r << "," << o;
    }
}

}  // namespace
}  // namespace trajrt::kernels
