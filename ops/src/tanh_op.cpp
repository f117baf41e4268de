// Tanh: y = tanh(x), elementwise; y has x's shape.
#include "op_registrations.h"

namespace trajrt {
namespace {

Status check(const OpCheck& c) { return c.expect_elementwise(); }

void run(const OpRun& r, size_t rows, const int*) {
  copy_input(r, rows);
  r.k->tanh(r.out, rows * r.out_size);
}

}  // namespace

const OpRegistration& register_tanh() {
  static const OpRegistration reg{OpKind::Tanh, check, prepare_nothing, run, flops_per_output};
  return reg;
}

}  // namespace trajrt
