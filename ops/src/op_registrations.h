// Internal to the op files: each op kind's registration (one per file, listed by
// registry.cpp) and the few run helpers two kinds share.
#pragma once

#include <variant>

#include "trajrt/ops/op.h"
#include "trajrt/ops/op_check.h"

namespace trajrt {

const OpRegistration& register_linear();
const OpRegistration& register_lstm();
const OpRegistration& register_gru_cell();
const OpRegistration& register_concat();
const OpRegistration& register_relu();
const OpRegistration& register_leaky_relu();
const OpRegistration& register_tanh();
const OpRegistration& register_scale();
const OpRegistration& register_additive_attention();
const OpRegistration& register_conv2d();
const OpRegistration& register_flatten();
const OpRegistration& register_edge_influence_sum();
const OpRegistration& register_edge_influence_mean();
const OpRegistration& register_edge_influence_max();
const OpRegistration& register_stack();

// Prepare of the kinds that need no scratch and multiply by no param.
Status prepare_nothing(const OpNode& op, OpPlan& plan);
// The FLOPs of the kinds that compute one value per output element.
uint64_t flops_per_output(const OpNode& op, const OpSize& size);
// A non-negative attr as a FLOP count factor (a negative one counts 0).
inline uint64_t flops_factor(int v) { return v < 0 ? 0 : static_cast<uint64_t>(v); }

// out = in[0], row by row (the first half of the in-place activations; Flatten whole).
void copy_input(const OpRun& r, size_t rows);
// Concat along the last axis: each input is `outer` blocks of its width, output block t
// is the inputs' blocks t side by side. Stack is the same bytes with outer = 1.
void concat_rows(const OpRun& r, size_t rows, size_t outer);

}  // namespace trajrt
