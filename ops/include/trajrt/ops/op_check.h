// OpCheck: what an op kind's load-time check sees of one op in a model file, and the
// checks every kind shares. The loader (validate_model.cpp) has already checked what
// does not depend on the kind: value, param and attrs indices are in range, inputs are
// produced before the op, and every value shape is static (no dynamic dim -1: the
// executor sizes each value from its shape, so a run-time length has nothing to size it).
// The kind's check (OpRegistration::check) then checks every size its kernel reads or
// writes; each error names the graph, the op, the value and both sizes.
#pragma once

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "trajrt/status.h"
#include "trajrt_generated.h"

namespace trajrt {

using Shape = std::vector<int>;

// Upper bound for sizes in op attrs: far above any Trajectron++ layer, low enough that
// products like 4 * hidden_size cannot overflow an int.
inline constexpr int kMaxAttrSize = 1 << 16;
inline bool size_ok(int v, int lo = 1) { return v >= lo && v <= kMaxAttrSize; }

template <typename... Args>
std::string cat(const Args&... args) {
  std::ostringstream os;
  (os << ... << args);
  return os.str();
}

std::string shape_str(const Shape& s);
// Element count, saturated at 2^40 (no real tensor is that big, and the product cannot overflow).
int64_t numel(const Shape& s);
Shape to_shape(const flatbuffers::Vector<int32_t>* v);

class OpCheck {
 public:
  // `shapes` and `names` are the graph's values; `label` names the graph ("agent 'X' encoder").
  OpCheck(const fb::Op& op, const fb::Model& model, const std::vector<Shape>& shapes,
          const std::vector<std::string>& names, const std::string& label)
      : op_(op), model_(model), shapes_(shapes), names_(names), label_(label) {}

  const fb::Op& op() const { return op_; }
  size_t inputs() const { return op_.inputs()->size(); }
  const Shape& in(size_t i) const { return shapes_[value_in(i)]; }
  const Shape& out(size_t i) const { return shapes_[value_out(i)]; }
  // "input 1 'x' [8,6]" / "output 'y' [8]": the value, its name and its shape.
  std::string in_desc(size_t i) const;
  std::string out_desc(size_t i = 0) const;
  Shape param_shape(size_t i) const;
  std::string param_desc(size_t i) const;  // "'name' shape [4,2]"

  // Errors: "<graph>: <Kind> op '<name>' <what>".
  Status error(const std::string& what) const;
  Status unsupported(const std::string& what) const;

  // The checks most kinds share.
  Status expect_io(size_t n_in_min, size_t n_in_max, size_t n_out) const;
  Status expect_params(size_t n) const;
  Status expect_param_shape(size_t i, const char* what, const Shape& expected) const;
  Status expect_no_attrs() const;
  Status attrs_missing(const char* type) const;
  // Every input has the output's shape (elementwise ops).
  Status expect_same_shape_io() const;
  // No attrs, no params, n_in_min..n_in_max inputs and one output: the ops without weights.
  Status expect_weightless(size_t n_in_min, size_t n_in_max) const;
  // One input, one output of its shape, no params, no attrs: Relu, Tanh.
  Status expect_elementwise() const;
  // Input i has shape `expected`; `what` says what it is ("hidden input").
  Status expect_in_shape(size_t i, const char* what, const Shape& expected) const;
  Status expect_out_shape(const Shape& expected) const;

  static constexpr size_t kAnyCount = static_cast<size_t>(-1);

 private:
  size_t value_in(size_t i) const {
    return static_cast<size_t>(op_.inputs()->Get(static_cast<flatbuffers::uoffset_t>(i)));
  }
  size_t value_out(size_t i) const {
    return static_cast<size_t>(op_.outputs()->Get(static_cast<flatbuffers::uoffset_t>(i)));
  }
  std::string value_desc(size_t v) const;

  const fb::Op& op_;
  const fb::Model& model_;
  const std::vector<Shape>& shapes_;
  const std::vector<std::string>& names_;
  const std::string& label_;
};

}  // namespace trajrt
