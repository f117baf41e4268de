// Linear: y = W x (+ b), W [out_features, in_features]. A sequence input [T, in]
// applies per time step: y is [T, out].
#include <algorithm>

#include "op_registrations.h"

namespace trajrt {
namespace {

Status check(const OpCheck& c) {
  const fb::LinearAttrs* a = c.op().attrs_as_LinearAttrs();
  if (!a) return c.attrs_missing("LinearAttrs");
  if (!size_ok(a->in_features()) || !size_ok(a->out_features()))
    return c.error(cat("has in/out features outside [1, ", kMaxAttrSize, "]"));
  TRAJRT_RETURN_IF_ERROR(c.expect_io(1, 1, 1));
  TRAJRT_RETURN_IF_ERROR(c.expect_params(a->bias() ? 2 : 1));
  if (c.param_shape(0) != Shape{a->out_features(), a->in_features()})
    return c.error(
        cat("weight ", c.param_desc(0), " does not match attrs in ", a->in_features(), "/out ", a->out_features()));
  if (a->bias()) TRAJRT_RETURN_IF_ERROR(c.expect_param_shape(1, "bias", {a->out_features()}));
  const Shape& x = c.in(0);
  if (x.empty() || x.back() != a->in_features())
    return c.error(cat(c.in_desc(0), " last dim does not match in_features ", a->in_features()));
  Shape y = x;
  y.back() = a->out_features();
  if (c.out(0) != y)
    return c.error(cat(c.out_desc(), " does not match ", c.in_desc(0), " with out_features ", a->out_features(),
                       " (expected ", shape_str(y), ")"));
  return Status::Ok();
}

Status prepare(const OpNode&, OpPlan& plan) {
  plan.packed_params = {0};
  return Status::Ok();
}

void run(const OpRun& r, size_t rows, const int*) {
  const auto& a = std::get<LinearAttrs>(r.op->attrs);
  const size_t in = static_cast<size_t>(a.in_features), o = static_cast<size_t>(a.out_features);
  const size_t vecs = r.in_size[0] / in;  // a sequence value applies per time step
  r.k->linear_packed(r.in[0], in, rows * vecs, in, r.packed[0], a.bias ? r.op->params[1]->data : nullptr, o, r.out, o,
                     false);
}

uint64_t flops(const OpNode& op, const OpSize& size) {
  const auto& a = std::get<LinearAttrs>(op.attrs);
  const uint64_t vectors = std::max<uint64_t>(1, size.in / static_cast<uint64_t>(std::max(1, a.in_features)));
  return flops_mul(flops_mul(2, flops_mul(flops_factor(a.in_features), flops_factor(a.out_features))), vectors);
}

}  // namespace

const OpRegistration& register_linear() {
  static const OpRegistration reg{OpKind::Linear, check, prepare, run, flops};
  return reg;
}

}  // namespace trajrt
