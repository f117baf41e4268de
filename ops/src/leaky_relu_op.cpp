// LeakyRelu: y = x >= 0 ? x : negative_slope * x, elementwise. The attrs are optional:
// without them the slope is the schema default 0.01.
#include <cmath>

#include "op_registrations.h"

namespace trajrt {
namespace {

Status check(const OpCheck& c) {
  const fb::Op& op = c.op();
  if (op.attrs_type() != fb::OpAttrs::NONE && !op.attrs_as_LeakyReluAttrs()) return c.attrs_missing("LeakyReluAttrs");
  if (const fb::LeakyReluAttrs* a = op.attrs_as_LeakyReluAttrs(); a && !std::isfinite(a->negative_slope()))
    return c.error("negative_slope is not finite");
  TRAJRT_RETURN_IF_ERROR(c.expect_io(1, 1, 1));
  TRAJRT_RETURN_IF_ERROR(c.expect_params(0));
  return c.expect_same_shape_io();
}

void run(const OpRun& r, size_t rows, const int*) {
  copy_input(r, rows);
  r.k->leaky_relu(r.out, rows * r.out_size, std::get<LeakyReluAttrs>(r.op->attrs).negative_slope);
}

}  // namespace

const OpRegistration& register_leaky_relu() {
  static const OpRegistration reg{OpKind::LeakyRelu, check, prepare_nothing, run, flops_per_output};
  return reg;
}

}  // namespace trajrt
