// Flatten: [C, H, W] (any shape) -> [C*H*W]; the same bytes per row.
#include "op_registrations.h"

namespace trajrt {
namespace {

Status check(const OpCheck& c) {
  TRAJRT_RETURN_IF_ERROR(c.expect_weightless(1, 1));
  const int64_t n_in = numel(c.in(0));
  if (c.out(0).size() != 1 || c.out(0)[0] != n_in)
    return c.error(cat(c.out_desc(), " is not the flattened ", c.in_desc(0), " [", n_in, "]"));
  return Status::Ok();
}

void run(const OpRun& r, size_t rows, const int*) { copy_input(r, rows); }

}  // namespace

const OpRegistration& register_flatten() {
  static const OpRegistration reg{OpKind::Flatten, check, prepare_nothing, run, flops_per_output};
  return reg;
}

}  // namespace trajrt
