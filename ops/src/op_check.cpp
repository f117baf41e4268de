#include "trajrt/ops/op_check.h"

namespace trajrt {

std::string shape_str(const Shape& s) {
  std::string out = "[";
  for (size_t i = 0; i < s.size(); ++i) out += (i ? "," : "") + std::to_string(s[i]);
  return out + "]";
}

int64_t numel(const Shape& s) {
  int64_t n = 1;
  for (int d : s) {
    if (d < 0) return -1;
    n *= d;
    if (n > (int64_t{1} << 40)) return int64_t{1} << 40;
  }
  return n;
}

Shape to_shape(const flatbuffers::Vector<int32_t>* v) {
  Shape s;
  if (v) s.assign(v->begin(), v->end());
  return s;
}

std::string OpCheck::value_desc(size_t v) const { return cat("'", names_[v], "' ", shape_str(shapes_[v])); }
std::string OpCheck::in_desc(size_t i) const { return cat("input ", i, " ", value_desc(value_in(i))); }
std::string OpCheck::out_desc(size_t i) const { return cat("output ", value_desc(value_out(i))); }

Shape OpCheck::param_shape(size_t i) const {
  return to_shape(model_.tensors()->Get(op_.params()->Get(static_cast<flatbuffers::uoffset_t>(i)))->shape());
}

std::string OpCheck::param_desc(size_t i) const {
  const fb::Tensor* t = model_.tensors()->Get(op_.params()->Get(static_cast<flatbuffers::uoffset_t>(i)));
  return cat("'", t->name()->str(), "' shape ", shape_str(to_shape(t->shape())));
}

Status OpCheck::error(const std::string& what) const {
  const char* name = op_.name() ? op_.name()->c_str() : "";
  return Status::CorruptModel(cat(label_, ": ", fb::EnumNameOpKind(op_.kind()), " op '", name, "' ", what));
}

Status OpCheck::unsupported(const std::string& what) const { return Status::Unsupported(error(what).message()); }

Status OpCheck::expect_io(size_t n_in_min, size_t n_in_max, size_t n_out) const {
  const size_t n_in = inputs();
  if (n_in < n_in_min || n_in > n_in_max) {
    if (n_in_min == n_in_max) return error(cat("expects ", n_in_min, " inputs, has ", n_in));
    return error(cat("expects at least ", n_in_min, " inputs, has ", n_in));
  }
  if (op_.outputs()->size() != n_out) return error(cat("expects ", n_out, " outputs, has ", op_.outputs()->size()));
  return Status::Ok();
}

Status OpCheck::expect_params(size_t n) const {
  const size_t have = op_.params() ? op_.params()->size() : 0;
  if (have != n) return error(cat("expects ", n, " params, has ", have));
  return Status::Ok();
}

Status OpCheck::expect_param_shape(size_t i, const char* what, const Shape& expected) const {
  if (param_shape(i) != expected)
    return error(cat(what, " ", param_desc(i), " does not match attrs (expected ", shape_str(expected), ")"));
  return Status::Ok();
}

Status OpCheck::expect_no_attrs() const {
  if (op_.attrs_type() != fb::OpAttrs::NONE)
    return error(cat("takes no attrs, has ", fb::EnumNameOpAttrs(op_.attrs_type())));
  return Status::Ok();
}

Status OpCheck::attrs_missing(const char* type) const { return error(cat("has no ", type, " attrs")); }

Status OpCheck::expect_same_shape_io() const {
  for (size_t i = 0; i < inputs(); ++i) {
    if (in(i) != out(0)) return error(cat(in_desc(i), " does not match ", out_desc()));
  }
  return Status::Ok();
}

Status OpCheck::expect_weightless(size_t n_in_min, size_t n_in_max) const {
  TRAJRT_RETURN_IF_ERROR(expect_no_attrs());
  TRAJRT_RETURN_IF_ERROR(expect_io(n_in_min, n_in_max, 1));
  return expect_params(0);
}

Status OpCheck::expect_elementwise() const {
  TRAJRT_RETURN_IF_ERROR(expect_weightless(1, 1));
  return expect_same_shape_io();
}

Status OpCheck::expect_in_shape(size_t i, const char* what, const Shape& expected) const {
  if (in(i) != expected) return error(cat(what, " ", in_desc(i), " is not ", shape_str(expected)));
  return Status::Ok();
}

Status OpCheck::expect_out_shape(const Shape& expected) const {
  if (out(0) != expected) return error(cat(out_desc(), " is not ", shape_str(expected)));
  return Status::Ok();
}

}  // namespace trajrt
