// Concat: along the last axis. Inputs and output have the same rank and the same
// leading dims (a sequence [T, a] with [T, b] gives [T, a + b]: per time step); the
// output's last dim is the sum of the inputs'.
#include <cstring>

#include "op_registrations.h"

namespace trajrt {
namespace {

Status check(const OpCheck& c) {
  TRAJRT_RETURN_IF_ERROR(c.expect_weightless(1, OpCheck::kAnyCount));
  const Shape& y = c.out(0);
  if (y.empty()) return c.error(cat(c.out_desc(), " is a scalar"));
  const Shape leading(y.begin(), y.end() - 1);
  int64_t sum = 0;
  for (size_t i = 0; i < c.inputs(); ++i) {
    const Shape& s = c.in(i);
    if (s.empty()) return c.error(cat(c.in_desc(i), " is a scalar"));
    if (Shape(s.begin(), s.end() - 1) != leading)
      return c.error(
          cat(c.in_desc(i), " leading dims do not match ", c.out_desc(), " (expected ", shape_str(leading), ")"));
    sum += s.back();
  }
  if (y.back() != sum)
    return c.error(cat(c.out_desc(), " last dim does not equal the sum of the input dims (", sum, ")"));
  return Status::Ok();
}

void run(const OpRun& r, size_t rows, const int*) {
  const size_t last = r.out_shape->empty() ? 1 : static_cast<size_t>(r.out_shape->back());
  concat_rows(r, rows, r.out_size / last);
}

}  // namespace

void concat_rows(const OpRun& r, size_t rows, size_t outer) {
  const size_t out_size = r.out_size;
  const size_t width = out_size / outer;
  for (size_t row = 0; row < rows; ++row) {
    size_t col = 0;
    for (size_t i = 0; i < r.in.size(); ++i) {
      const size_t w = r.in_size[i] / outer;
      const float* src = r.in[i] + row * r.in_size[i];
      float* dst = r.out + row * out_size;
      for (size_t t = 0; t < outer; ++t) std::memcpy(dst + t * width + col, src + t * w, w * sizeof(float));
      col += w;
    }
  }
}

const OpRegistration& register_concat() {
  static const OpRegistration reg{OpKind::Concat, check, prepare_nothing, run, flops_per_output};
  return reg;
}

}  // namespace trajrt
