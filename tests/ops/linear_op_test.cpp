// Linear on every kernel path against the double reference, at sizes around each
// path's tiles (rows around its row block, in around its vector width, out around its
// packed panel), for a vector and a sequence input, with and without bias.
#include <gtest/gtest.h>

#include "op_runner.h"
#include "reference.h"

namespace trajrt::testing {
namespace {

class LinearOp : public ::testing::TestWithParam<const kernels::KernelTable*> {};

void check_linear(const kernels::KernelTable& k, size_t rows, size_t T, size_t in, size_t out, bool bias,
                  std::mt19937& rng) {
  auto W = random_floats(rng, out * in, 0.5f), b = random_floats(rng, out), x = random_floats(rng, rows * T * in);
  OpRunner op(OpKind::Linear, LinearAttrs{static_cast<int>(in), static_cast<int>(out), bias});
  op.add_param({static_cast<int>(out), static_cast<int>(in)}, W);
  if (bias) op.add_param({static_cast<int>(out)}, b);
  const std::vector<int> seq = T > 1 ? std::vector<int>{static_cast<int>(T)} : std::vector<int>{};
  auto shape = [&](size_t last) {
    auto s = seq;
    s.push_back(static_cast<int>(last));
    return s;
  };
  op.add_input(shape(in), x);
  op.set_output(shape(out));
  ASSERT_TRUE(op.prepare(k, rows).ok());
  op.run();
  Doubles expected;
  for (size_t v = 0; v < rows * T; ++v) {
    const Doubles y = linear_ref(x.data() + v * in, in, W, bias ? b.data() : nullptr, out);
    expected.insert(expected.end(), y.begin(), y.end());
  }
  EXPECT_LE(normalized_error(op.output(), expected), 1e-6)
      << k.name << " rows " << rows << " T " << T << " in " << in << " out " << out << " bias " << bias;
}

TEST_P(LinearOp, MatchesReferenceAroundTheTiles) {
  const kernels::KernelTable& k = *GetParam();
  const PathTiles t = tiles_of(k);
  std::mt19937 rng(1);
  for (size_t rows : sizes_around(t.rows))
    for (size_t in : sizes_around(t.vector))
      for (size_t out : sizes_around(t.panel)) check_linear(k, rows, 1, in, out, (rows + in + out) % 2 == 0, rng);
  for (size_t T : {2, 8}) check_linear(k, t.rows + 1, T, t.vector + 1, t.panel - 1, true, rng);
}

TRAJRT_ON_EVERY_KERNEL_PATH(LinearOp);

}  // namespace
}  // namespace trajrt::testing
