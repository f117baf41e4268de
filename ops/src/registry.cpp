// The one list of op kinds this runtime implements.
//
// Adding an op kind (docs/adding_an_op.md): add it to OpKind in schema/trajrt.fbs,
// write ops/src/<kind>_op.cpp with its check, prepare, run and flops ending in
// register_<kind>(), declare that in op_registrations.h, add one line below, add the
// file to ops/CMakeLists.txt, and test it in tests/ops/<kind>_op_test.cpp with the op
// runner (tests/ops/op_runner.h) against its scalar reference.
#include "op_registrations.h"

#include <cstring>

namespace trajrt {

const OpRegistration* op_registration(OpKind kind) {
  static const OpRegistration* const table[] = {
      &register_linear(),
      &register_lstm(),
      &register_gru_cell(),
      &register_concat(),
      &register_relu(),
      &register_leaky_relu(),
      &register_tanh(),
      &register_scale(),
      &register_additive_attention(),
      &register_conv2d(),
      &register_flatten(),
      &register_edge_influence_sum(),
      &register_edge_influence_mean(),
      &register_edge_influence_max(),
      &register_stack(),
  };
  static_assert(sizeof(table) / sizeof(table[0]) == static_cast<size_t>(OpKind::MAX) + 1,
                "every OpKind has one registration");
  const auto i = static_cast<size_t>(kind);
  if (i >= sizeof(table) / sizeof(table[0])) return nullptr;
  return table[i];
}

uint64_t flops_mul(uint64_t a, uint64_t b) { return (b != 0 && a > kFlopsSaturated / b) ? kFlopsSaturated : a * b; }

uint64_t flops_add(uint64_t a, uint64_t b) { return a > kFlopsSaturated - b ? kFlopsSaturated : a + b; }

uint64_t flops_per_output(const OpNode&, const OpSize& size) { return size.out; }

Status prepare_nothing(const OpNode&, OpPlan&) { return Status::Ok(); }

void copy_input(const OpRun& r, size_t rows) { std::memcpy(r.out, r.in[0], rows * r.out_size * sizeof(float)); }

}  // namespace trajrt
