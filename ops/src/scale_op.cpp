// Scale: y = x * s, s a [1] value per row (inputs [x, s]); y has x's shape.
#include "op_registrations.h"

namespace trajrt {
namespace {

Status check(const OpCheck& c) {
  TRAJRT_RETURN_IF_ERROR(c.expect_weightless(2, 2));
  if (numel(c.in(1)) != 1) return c.error(cat("scale ", c.in_desc(1), " is not [1]"));
  if (c.in(0) != c.out(0)) return c.error(cat(c.out_desc(), " does not match ", c.in_desc(0)));
  return Status::Ok();
}

void run(const OpRun& r, size_t rows, const int*) {
  const float* x = r.in[0];
  const float* s = r.in[1];
  const size_t n = r.out_size, ss = r.in_size[1];
  for (size_t row = 0; row < rows; ++row)
    for (size_t j = 0; j < n; ++j) r.out[row * n + j] = x[row * n + j] * s[row * ss];
}

}  // namespace

const OpRegistration& register_scale() {
  static const OpRegistration reg{OpKind::Scale, check, prepare_nothing, run, flops_per_output};
  return reg;
}

}  // namespace trajrt
