// Conv2d: x [in_channels, H, W] -> y [out_channels, (H - kh) / sh + 1, (W - kw) / sw + 1],
// params [W (out, in, kh, kw), b (out)]: a direct convolution without padding. The
// kernel does not pad, so a model asking for padding is refused (the converter always
// writes [0, 0]: Trajectron++'s map encoder does not pad), as is a kernel larger than
// its input.
#include "op_registrations.h"

namespace trajrt {
namespace {

bool pair_ok(const flatbuffers::Vector<int32_t>* v, int min) {
  return v && v->size() == 2 && size_ok(v->Get(0), min) && size_ok(v->Get(1), min);
}

Status check_attrs(const OpCheck& c, const fb::Conv2dAttrs& a) {
  if (!pair_ok(a.kernel(), 1) || !pair_ok(a.stride(), 1) || !pair_ok(a.padding(), 0))
    return c.error("needs kernel and stride of 2 positive ints and padding of 2 non-negative ints");
  if (a.padding()->Get(0) != 0 || a.padding()->Get(1) != 0)
    return c.unsupported(cat("has padding [", a.padding()->Get(0), ",", a.padding()->Get(1),
                             "]: this runtime's convolution does not pad (only [0,0] is supported)"));
  if (!size_ok(a.in_channels()) || !size_ok(a.out_channels()))
    return c.error(cat("has channel counts outside [1, ", kMaxAttrSize, "]"));
  return Status::Ok();
}

Status check(const OpCheck& c) {
  const fb::Conv2dAttrs* a = c.op().attrs_as_Conv2dAttrs();
  if (!a) return c.attrs_missing("Conv2dAttrs");
  TRAJRT_RETURN_IF_ERROR(check_attrs(c, *a));
  TRAJRT_RETURN_IF_ERROR(c.expect_io(1, 1, 1));
  TRAJRT_RETURN_IF_ERROR(c.expect_params(2));
  const int kh = a->kernel()->Get(0), kw = a->kernel()->Get(1);
  TRAJRT_RETURN_IF_ERROR(c.expect_param_shape(0, "weight", {a->out_channels(), a->in_channels(), kh, kw}));
  TRAJRT_RETURN_IF_ERROR(c.expect_param_shape(1, "bias", {a->out_channels()}));
  const Shape& x = c.in(0);
  if (x.size() != 3 || x[0] != a->in_channels())
    return c.error(cat(c.in_desc(0), " is not [", a->in_channels(), ", H, W]"));
  Shape expected{a->out_channels(), 0, 0};
  for (flatbuffers::uoffset_t d = 0; d < 2; ++d) {
    const int n = x[d + 1], k = a->kernel()->Get(d), s = a->stride()->Get(d);
    if (n < k)
      return c.error(cat(c.in_desc(0), " is smaller than the kernel ", shape_str({kh, kw}), " (dim ", d + 1, ": ", n,
                         " < ", k, ")"));
    expected[d + 1] = (n - k) / s + 1;
  }
  if (c.out(0) != expected)
    return c.error(cat(c.out_desc(), " does not match the convolution of ", shape_str(x), " (expected ",
                       shape_str(expected), ")"));
  return Status::Ok();
}

void run(const OpRun& r, size_t rows, const int*) {
  const auto& a = std::get<Conv2dAttrs>(r.op->attrs);
  const std::vector<int>& x = *r.in_shape[0];
  for (size_t row = 0; row < rows; ++row)
    r.k->conv2d(r.in[0] + row * r.in_size[0], static_cast<size_t>(x[0]), static_cast<size_t>(x[1]),
                static_cast<size_t>(x[2]), r.op->params[0]->data, r.op->params[1]->data,
                static_cast<size_t>(a.out_channels), static_cast<size_t>(a.kernel[0]), static_cast<size_t>(a.kernel[1]),
                static_cast<size_t>(a.stride[0]), static_cast<size_t>(a.stride[1]), r.out + row * r.out_size);
}

// Each output element: a product over in_channels x kernel.
uint64_t flops(const OpNode& op, const OpSize& size) {
  const auto& a = std::get<Conv2dAttrs>(op.attrs);
  return flops_mul(flops_mul(2, size.out), flops_mul(flops_factor(a.in_channels),
                                                     flops_mul(flops_factor(a.kernel[0]), flops_factor(a.kernel[1]))));
}

}  // namespace

const OpRegistration& register_conv2d() {
  static const OpRegistration reg{OpKind::Conv2d, check, prepare_nothing, run, flops};
  return reg;
}

}  // namespace trajrt
