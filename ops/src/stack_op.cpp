// Stack: n values [D] -> [n, D] (the bi-rnn edge influence's input sequence). Per batch
// row these are the same bytes as a Concat of the inputs.
#include "op_registrations.h"

namespace trajrt {
namespace {

Status check(const OpCheck& c) {
  TRAJRT_RETURN_IF_ERROR(c.expect_weightless(1, OpCheck::kAnyCount));
  const Shape& y = c.out(0);
  if (y.size() != 2 || y[0] != static_cast<int>(c.inputs()))
    return c.error(cat(c.out_desc(), " is not [", c.inputs(), ", D]"));
  for (size_t i = 0; i < c.inputs(); ++i) {
    if (c.in(i) != Shape{y[1]}) return c.error(cat(c.in_desc(i), " is not a row [", y[1], "] of ", c.out_desc()));
  }
  return Status::Ok();
}

void run(const OpRun& r, size_t rows, const int*) { concat_rows(r, rows, 1); }

}  // namespace

const OpRegistration& register_stack() {
  static const OpRegistration reg{OpKind::Stack, check, prepare_nothing, run, flops_per_output};
  return reg;
}

}  // namespace trajrt
