// The ops without weights on every kernel path against the double reference: Relu,
// LeakyRelu and Tanh (lengths around each path's vector width), Scale, Flatten, Concat
// (vectors and per-time-step sequences) and Stack; and the registry: one registration
// per OpKind, under its own kind.
#include <gtest/gtest.h>

#include <cmath>

#include "op_runner.h"
#include "reference.h"

namespace trajrt::testing {
namespace {

class ShapeOps : public ::testing::TestWithParam<const kernels::KernelTable*> {};

template <typename F>
void check_activation(const kernels::KernelTable& k, OpKind kind, OpAttrs attrs, size_t n, F ref, std::mt19937& rng) {
  const size_t rows = 3;
  auto x = random_floats(rng, rows * n, 4.f);
  OpRunner op(kind, attrs);
  op.add_input({static_cast<int>(n)}, x);
  op.set_output({static_cast<int>(n)});
  ASSERT_TRUE(op.prepare(k, rows).ok());
  op.run();
  Doubles expected;
  for (float v : x) expected.push_back(ref(v));
  EXPECT_LE(normalized_error(op.output(), expected), 1e-6) << k.name << " " << fb::EnumNameOpKind(kind) << " n " << n;
}

TEST_P(ShapeOps, ActivationsMatchReferenceAroundTheVectorWidth) {
  const kernels::KernelTable& k = *GetParam();
  std::mt19937 rng(8);
  for (size_t n : sizes_around(tiles_of(k).vector)) {
    check_activation(
        k, OpKind::Relu, std::monostate{}, n, [](double v) { return v > 0 ? v : 0.0; }, rng);
    check_activation(
        k, OpKind::LeakyRelu, LeakyReluAttrs{0.2f}, n,
        [](double v) { return v >= 0 ? v : static_cast<double>(0.2f) * v; }, rng);
    check_activation(
        k, OpKind::Tanh, std::monostate{}, n, [](double v) { return std::tanh(v); }, rng);
  }
}

TEST_P(ShapeOps, ScaleAndFlatten) {
  const kernels::KernelTable& k = *GetParam();
  std::mt19937 rng(9);
  const size_t rows = 4;
  auto x = random_floats(rng, rows * 2 * 3 * 5), s = random_floats(rng, rows);
  OpRunner scale(OpKind::Scale, std::monostate{});
  scale.add_input({30}, x);
  scale.add_input({1}, s);
  scale.set_output({30});
  ASSERT_TRUE(scale.prepare(k, rows).ok());
  scale.run();
  std::vector<float> expected;  // one float product per element: exact
  for (size_t i = 0; i < x.size(); ++i) expected.push_back(x[i] * s[i / 30]);
  EXPECT_EQ(scale.output(), expected);

  OpRunner flatten(OpKind::Flatten, std::monostate{});
  flatten.add_input({2, 3, 5}, x);
  flatten.set_output({30});
  ASSERT_TRUE(flatten.prepare(k, rows).ok());
  flatten.run();
  EXPECT_EQ(flatten.output(), x);
}

TEST_P(ShapeOps, ConcatPerTimeStepAndStack) {
  const kernels::KernelTable& k = *GetParam();
  std::mt19937 rng(10);
  const size_t rows = 3, T = 4, a = 5, b = 2;
  auto xa = random_floats(rng, rows * T * a), xb = random_floats(rng, rows * T * b);
  OpRunner concat(OpKind::Concat, std::monostate{});
  concat.add_input({static_cast<int>(T), static_cast<int>(a)}, xa);
  concat.add_input({static_cast<int>(T), static_cast<int>(b)}, xb);
  concat.set_output({static_cast<int>(T), static_cast<int>(a + b)});
  ASSERT_TRUE(concat.prepare(k, rows).ok());
  concat.run();
  std::vector<float> expected;
  for (size_t r = 0; r < rows; ++r)
    for (size_t t = 0; t < T; ++t) {
      expected.insert(expected.end(), xa.begin() + static_cast<long>((r * T + t) * a),
                      xa.begin() + static_cast<long>((r * T + t + 1) * a));
      expected.insert(expected.end(), xb.begin() + static_cast<long>((r * T + t) * b),
                      xb.begin() + static_cast<long>((r * T + t + 1) * b));
    }
  EXPECT_EQ(concat.output(), expected);

  OpRunner stack(OpKind::Stack, std::monostate{});
  std::vector<std::vector<float>> rows_in;
  for (size_t i = 0; i < 3; ++i) {
    rows_in.push_back(random_floats(rng, rows * a));
    stack.add_input({static_cast<int>(a)}, rows_in.back());
  }
  stack.set_output({3, static_cast<int>(a)});
  ASSERT_TRUE(stack.prepare(k, rows).ok());
  stack.run();
  expected.clear();
  for (size_t r = 0; r < rows; ++r)
    for (const auto& in : rows_in)
      expected.insert(expected.end(), in.begin() + static_cast<long>(r * a),
                      in.begin() + static_cast<long>((r + 1) * a));
  EXPECT_EQ(stack.output(), expected);
}

TRAJRT_ON_EVERY_KERNEL_PATH(ShapeOps);

TEST(OpRegistry, OneRegistrationPerKindUnderItsKind) {
  for (int i = 0; i <= static_cast<int>(OpKind::MAX); ++i) {
    const auto kind = static_cast<OpKind>(i);
    const OpRegistration* reg = op_registration(kind);
    ASSERT_NE(reg, nullptr) << fb::EnumNameOpKind(kind);
    EXPECT_EQ(reg->kind, kind) << fb::EnumNameOpKind(kind);
    ASSERT_NE(reg->check, nullptr) << fb::EnumNameOpKind(kind);
    ASSERT_NE(reg->flops, nullptr) << fb::EnumNameOpKind(kind);  // the load budget counts every op
    const bool refused = kind == OpKind::Sum || kind == OpKind::Mean || kind == OpKind::Max;
    EXPECT_EQ(reg->run == nullptr, refused) << fb::EnumNameOpKind(kind);
  }
  EXPECT_EQ(op_registration(static_cast<OpKind>(200)), nullptr);
}

}  // namespace
}  // namespace trajrt::testing
