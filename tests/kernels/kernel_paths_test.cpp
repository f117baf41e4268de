// Every kernel path against the scalar reference on random inputs, at sizes below,
// at and above the vector widths (the tails are where SIMD bugs live).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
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
  // rows: the row blocks and their tails (4 + 4, 5 + 4, 5 + 4 + 4 after 6-row blocks) and
  // the dot layout's groups of W / out rows with a partial last one.
  for (size_t rows : {1, 2, 3, 5, 6, 7, 8, 9, 13, 14, 19, 31}) {
    for (size_t in : {1, 2, 7, 16, 17, 91, 128}) {
      for (size_t out : {1, 2, 3, 4, 5, 6, 8, 9, 15, 16, 17, 33, 64, 65, 384}) {  // <= W/2: the dot layout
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
  for (size_t H : {8, 16, 17, 32, 40, 48, 64, 96, 128}) {  // 40, 48, 64: ped_dims_h16; 96: veh_robot_dims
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
      // The hoisted form: gi = base + a * Wa, against forming gi first with the reference.
      for (size_t na : {1, 2, 3}) {
        auto base = random_vec(rng, rows * 3 * H, 3.f), act = random_vec(rng, rows * na, 2.f);
        auto Wa = random_vec(rng, na * 3 * H, 0.5f);
        std::vector<float> gi_full(base);
        for (size_t r = 0; r < rows; ++r)
          for (size_t j = 0; j < 3 * H; ++j)
            for (size_t s = 0; s < na; ++s) gi_full[r * 3 * H + j] += act[r * na + s] * Wa[s * 3 * H + j];
        auto q0 = random_vec(rng, rows * H), q1 = q0;
        const auto h_prev = q0;
        ref.gru_cell(gi_full.data(), gh.data(), rows, H, q0.data());
        k.gru_cell_hoisted(base.data(), act.data(), na, Wa.data(), gh.data(), rows, H, q1.data(), q1.data());
        for (size_t i = 0; i < rows * H; ++i)
          ASSERT_NEAR(q0[i], q1[i], 3e-6f) << k.name << " gru hoisted, H " << H << " na " << na;
        // Out of place (h_prev != h, the decoder's alternating buffers): the same bits, h_prev untouched.
        auto prev = h_prev;
        std::vector<float> out(rows * H, NAN);
        k.gru_cell_hoisted(base.data(), act.data(), na, Wa.data(), gh.data(), rows, H, prev.data(), out.data());
        ASSERT_EQ(prev, h_prev) << k.name;
        ASSERT_EQ(0, std::memcmp(out.data(), q1.data(), out.size() * sizeof(float))) << k.name << " H " << H;
      }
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

TEST_P(KernelPaths, FastActivationsAreAccurateAndKeepNaN) {
  // The SIMD paths approximate tanh and sigmoid: check them densely against libm over
  // the whole range, including the clamp, the small-x branch and non-finite inputs.
  const KernelTable& k = *GetParam();
  std::vector<float> x;
  for (float v = -12.f; v <= 12.f; v += 0.0007f) x.push_back(v);
  for (float v : {0.f, -0.f, 1e-30f, -3e-4f, 4e-4f, 7.99f, 8.01f, 1e30f, -1e30f}) x.push_back(v);
  auto y = x;
  k.tanh(y.data(), y.size());
  double worst = 0;
  for (size_t i = 0; i < x.size(); ++i) worst = std::max(worst, std::fabs(double(y[i]) - std::tanh(double(x[i]))));
  EXPECT_LT(worst, 6e-7) << k.name;
  const float inf = INFINITY;
  std::vector<float> special = {NAN, inf, -inf};
  k.tanh(special.data(), special.size());
  EXPECT_TRUE(std::isnan(special[0])) << k.name;
  EXPECT_NEAR(special[1], 1.f, 2e-7f) << k.name;  // the rational form at the clamp: 1 to an ulp
  EXPECT_NEAR(special[2], -1.f, 2e-7f) << k.name;
  // A NaN gate pre-activation must reach the hidden state, never be clamped away.
  for (size_t H : {16, 17}) {
    std::vector<float> gi(3 * H, 0.1f), gh(3 * H, 0.2f), h(H, 0.3f);
    gi[1] = NAN;
    k.gru_cell(gi.data(), gh.data(), 1, H, h.data());
    EXPECT_TRUE(std::isnan(h[1])) << k.name;
    EXPECT_FALSE(std::isnan(h[2])) << k.name;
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
