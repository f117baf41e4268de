// Conv2d on every kernel path against the double reference: kernels and strides as the
// map encoder uses them and at the edges (kernel equal to the input, stride larger than
// the kernel), channel counts around each path's vector width.
#include <gtest/gtest.h>

#include "op_runner.h"
#include "reference.h"

namespace trajrt::testing {
namespace {

struct Conv {
  size_t cin, h, w, cout, kh, kw, sh, sw;
};

Doubles conv_ref(const Conv& c, const std::vector<float>& x, const std::vector<float>& W, const std::vector<float>& b,
                 size_t rows) {
  const size_t ho = (c.h - c.kh) / c.sh + 1, wo = (c.w - c.kw) / c.sw + 1;
  Doubles y;
  for (size_t r = 0; r < rows; ++r)
    for (size_t o = 0; o < c.cout; ++o)
      for (size_t i = 0; i < ho; ++i)
        for (size_t j = 0; j < wo; ++j) {
          double acc = b[o];
          for (size_t ci = 0; ci < c.cin; ++ci)
            for (size_t u = 0; u < c.kh; ++u)
              for (size_t v = 0; v < c.kw; ++v)
                acc += static_cast<double>(W[((o * c.cin + ci) * c.kh + u) * c.kw + v]) *
                       x[r * c.cin * c.h * c.w + (ci * c.h + i * c.sh + u) * c.w + j * c.sw + v];
          y.push_back(acc);
        }
  return y;
}

void check_conv(const kernels::KernelTable& k, const Conv& c, size_t rows, std::mt19937& rng) {
  auto x = random_floats(rng, rows * c.cin * c.h * c.w), W = random_floats(rng, c.cout * c.cin * c.kh * c.kw, 0.3f);
  auto b = random_floats(rng, c.cout);
  auto i = [](size_t v) { return static_cast<int>(v); };
  OpRunner op(OpKind::Conv2d, Conv2dAttrs{i(c.cin), i(c.cout), {i(c.kh), i(c.kw)}, {i(c.sh), i(c.sw)}, {0, 0}});
  op.add_param({i(c.cout), i(c.cin), i(c.kh), i(c.kw)}, W);
  op.add_param({i(c.cout)}, b);
  op.add_input({i(c.cin), i(c.h), i(c.w)}, x);
  op.set_output({i(c.cout), i((c.h - c.kh) / c.sh + 1), i((c.w - c.kw) / c.sw + 1)});
  ASSERT_TRUE(op.prepare(k, rows).ok());
  op.run();
  EXPECT_LE(normalized_error(op.output(), conv_ref(c, x, W, b, rows)), 1e-6)
      << k.name << " cin " << c.cin << " " << c.h << "x" << c.w << " cout " << c.cout << " k " << c.kh << "x" << c.kw
      << " s " << c.sh << "x" << c.sw;
}

class Conv2dOp : public ::testing::TestWithParam<const kernels::KernelTable*> {};

TEST_P(Conv2dOp, MatchesReference) {
  const kernels::KernelTable& k = *GetParam();
  const size_t W = tiles_of(k).vector;
  std::mt19937 rng(7);
  for (size_t cout : {size_t{1}, W - 1, W, W + 1}) {
    check_conv(k, {3, 20, 20, cout, 5, 5, 2, 2}, 2, rng);  // the map encoder's first layer, smaller
    check_conv(k, {cout, 9, 7, 4, 3, 3, 1, 2}, 1, rng);
  }
  check_conv(k, {2, 4, 5, 3, 4, 5, 1, 1}, 3, rng);  // kernel as large as the input: one output
  check_conv(k, {2, 9, 9, 3, 2, 3, 4, 3}, 2, rng);  // stride larger than the kernel
}

TRAJRT_ON_EVERY_KERNEL_PATH(Conv2dOp);

}  // namespace
}  // namespace trajrt::testing
