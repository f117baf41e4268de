// Relu: y = max(x, 0), elementwise; y has x's shape.
#include "op_registrations.h"

namespace trajrt {
namespace {

Status check(const OpCheck& c) { return c.expect_elementwise(); }

void run(const OpRun& r, size_t rows, const int*) {
  copy_input(r, rows);
  r.k->relu(r.out, rows * r.out_size);
}

}  // namespace

const OpRegistration& register_relu() {
  static const OpRegistration reg{OpKind::Relu, check, prepare_nothing, run, flops_per_output};
  return reg;
}

}  // namespace trajrt
