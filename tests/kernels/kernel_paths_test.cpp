// Every kernel path against the scalar reference on random inputs, at sizes below,
// at and above the vector widths (the tails are where SIMD bugs live).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "trajrt/kernels/kernel_table.h"

namespace trajrt::kernels {
namespace {

std::vector<float> random_vec(std::mt19937& rng, size_t n, float scale = 1.f) {
  std::uniform_real_distribution<float> u(-scale, scale);
  std::vector<float> v(n);
  for (auto& x : v) x = u(rng);
  return v;
}

class KernelPaths : public ::testing::TestWithParam<const KernelTable*> {};

TEST_P(KernelPaths, LinearPackedMatchesReference) {
  const KernelTable& k = *GetParam();
  const KernelTable& ref = scalar_kernels();
  std::mt19937 rng(11);
  for (size_t rows : {1, 2, 5, 6, 7, 13, 31}) {
    for (size_t in : {1, 2, 7, 16, 17, 91, 128}) {
      for (size_t out : {1, 2, 15, 16, 17, 33, 64, 65, 384}) {
        const size_t ldx = in + 3, ldy = out + 5;
        auto x = random_vec(rng, rows * ldx), W = random_vec(rng, out * in, 0.3f), b = random_vec(rng, out);
        for (bool accumulate : {false, true}) {
          for (bool bias : {false, true}) {
            auto y0 = random_vec(rng, rows * ldy), y1 = y0;
            std::vector<float> packed(k.packed_floats(out, in));
            k.pack_linear(W.data(), out, in, packed.data());
            k.linear_packed(x.data(), ldx, rows, in, packed.data(), bias ? b.data() : nullptr, out, y1.data(), ldy,
                            accumulate);
            ref.linear(x.data(), ldx, rows, in, W.data(), bias ? b.data() : nullptr, out, y0.data(), ldy, accumulate);
            for (size_t r = 0; r < rows; ++r)
              for (size_t c = 0; c < ldy; ++c) {
                const float a = y0[r * ldy + c], e = y1[r * ldy + c];
                if (c >= out) {
                  ASSERT_EQ(a, e) << "wrote past the output at column " << c;  // padding untouched
                } else {
                  ASSERT_NEAR(a, e, 2e-5f * (1.f + std::sqrt(static_cast<float>(in))))
                      << k.name << " rows " << rows << " in " << in << " out " << out;
                }
              }
          }
        }
      }
    }
  }
}

TEST_P(KernelPaths, CellsAndActivationsMatchReference) {
  const KernelTable& k = *GetParam();
  const KernelTable& ref = scalar_kernels();
  std::mt19937 rng(5);
  for (size_t H : {8, 16, 17, 32, 128}) {
    for (size_t rows : {1, 3, 8}) {
      auto gates = random_vec(rng, rows * 4 * H, 4.f);
      auto h0 = random_vec(rng, rows * H), c0 = random_vec(rng, rows * H);
      auto h1 = h0, c1 = c0;
      std::vector<unsigned char> active(rows, 1);
      active[0] = 0;
      ref.lstm_cell(gates.data(), rows, H, active.data(), h0.data(), c0.data());
      k.lstm_cell(gates.data(), rows, H, active.data(), h1.data(), c1.data());
      for (size_t i = 0; i < rows * H; ++i) {
        ASSERT_NEAR(h0[i], h1[i], 2e-6f) << k.name << " lstm h, H " << H;
        ASSERT_NEAR(c0[i], c1[i], 2e-6f) << k.name << " lstm c, H " << H;
      }
      auto gi = random_vec(rng, rows * 3 * H, 4.f), gh = random_vec(rng, rows * 3 * H, 4.f);
      auto g0 = random_vec(rng, rows * H), g1 = g0;
      ref.gru_cell(gi.data(), gh.data(), rows, H, g0.data());
      k.gru_cell(gi.data(), gh.data(), rows, H, g1.data());
      for (size_t i = 0; i < rows * H; ++i) ASSERT_NEAR(g0[i], g1[i], 2e-6f) << k.name << " gru, H " << H;
    }
  }
  for (size_t n : {1, 7, 15, 16, 17, 33, 100}) {
    auto x = random_vec(rng, n, 6.f);
    for (int which = 0; which < 3; ++which) {
      auto a = x, b = x;
      if (which == 0) ref.tanh(a.data(), n), k.tanh(b.data(), n);
      if (which == 1) ref.relu(a.data(), n), k.relu(b.data(), n);
      if (which == 2) ref.leaky_relu(a.data(), n, 0.2f), k.leaky_relu(b.data(), n, 0.2f);
      for (size_t i = 0; i < n; ++i) ASSERT_NEAR(a[i], b[i], 1e-6f) << k.name << " activation " << which << " n " << n;
    }
  }
}

std::vector<const KernelTable*> paths() {
  size_t n = 0;
  const KernelTable* const* t = available_kernels(&n);
  return std::vector<const KernelTable*>(t, t + n);
}

INSTANTIATE_TEST_SUITE_P(Available, KernelPaths, ::testing::ValuesIn(paths()),
                         [](const ::testing::TestParamInfo<const KernelTable*>& p) {
                           return std::string(p.param->name);
                         });

TEST(KernelDispatch, SelectsByNameAndRefusesUnknown) {
  EXPECT_NE(select_kernels(nullptr), nullptr);
  EXPECT_STREQ(select_kernels("scalar")->name, "scalar");
  EXPECT_EQ(select_kernels("sse9"), nullptr);
  size_t n = 0;
  const KernelTable* const* t = available_kernels(&n);
  ASSERT_GE(n, 1u);
  EXPECT_STREQ(t[n - 1]->name, "scalar");
  EXPECT_EQ(select_kernels(nullptr), t[0]);
}

}  // namespace
}  // namespace trajrt::kernels
