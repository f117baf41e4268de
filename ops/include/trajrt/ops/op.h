// One op kind's implementation behind one registration, the way TFLite Micro keeps a
// kernel's Prepare and Eval together behind Register_FULLY_CONNECTED().
//
// Each op kind lives in one file, ops/src/<kind>_op.cpp, which holds everything about it:
//   check    at load (ModelFile): every size its run function reads or writes, checked
//            against its input/output values, params and attrs (OpCheck, op_check.h);
//   prepare  at GraphExecutor::prepare: its scratch floats per row and which params it
//            multiplies by (the executor packs those into the kernel path's layout);
//   run      at GraphExecutor::run: the op on rows [0, rows) of its bound operands;
//   flops    at load (model_budget.cpp, LoadOptions::max_flops_per_agent): what one run
//            costs per batch row.
// registry.cpp lists them (op_registration(kind)); see docs/adding_an_op.md.
//
// Allocation: run() allocates nothing (its OpRun is built and bound before).
// Thread-safety: an OpRun belongs to one executor: one run at a time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "trajrt/kernels/kernel_table.h"
#include "trajrt/model_graph.h"
#include "trajrt/status.h"

namespace trajrt {

class OpCheck;

// A hoisted GRUCell input (GraphExecutor's rewrite "hoist W_ih * [loop-invariant inputs]"):
// `base` is [rows][3H] W_ih * [invariant part] + b_ih, computed before the loop; the
// varying parts (the fed-back action) are multiplied per run.
struct GruHoistedInput {
  struct Part {
    const float* x;  // [rows][width] the varying input
    size_t width;
    const float* packed;  // its W_ih columns: packed for linear_packed, or [width][3H] if fused_cell
  };
  const float* base = nullptr;
  bool fused_cell = false;  // the cell kernel adds the varying parts itself (gru_cell_hoisted)
  std::vector<Part> varying;
};

// Per-op state set from outside the graph: by the online encoder (carried LSTM state,
// attention key masks), the decoder (a GRUCell's step-0 recurrent table) and the
// executor's rewrites (a hoisted GRUCell input). Null fields: the op runs as written.
struct OpState {
  float* carry_h = nullptr;  // LSTM: [rows][H] state carried across runs
  float* carry_c = nullptr;
  const unsigned char* key_mask = nullptr;  // AdditiveAttention: [rows][keys] present
  const float* recurrent = nullptr;         // GRUCell: [rows][3H] W_hh h + b_hh given
  const GruHoistedInput* hoist = nullptr;   // GRUCell: W_ih x computed in parts
};

// What an op asks of its executor at prepare.
struct OpPlan {
  size_t scratch_floats_per_row = 0;  // op-private scratch, live only while the op runs
  std::vector<size_t> packed_params;  // params multiplied by: packed with pack_linear
  // Of those, the ones whose product may run in bf16 (Precision::bf16, the decoder step's
  // recurrent W_hh): also packed with pack_linear_bf16 when the executor runs bf16.
  std::vector<size_t> bf16_params;
};

// One op's bound operands: every pointer an op's run function uses.
struct OpRun {
  const OpNode* op = nullptr;  // kind, attrs, params (raw weights)
  const kernels::KernelTable* k = nullptr;
  std::vector<const float*> in;                   // [rows][in_size[i]] each
  std::vector<size_t> in_size;                    // floats per row
  std::vector<const std::vector<int>*> in_shape;  // per row, no batch dim
  float* out = nullptr;                           // [rows][out_size]
  size_t out_size = 0;
  const std::vector<int>* out_shape = nullptr;
  std::vector<const float*> packed;  // per param: its packed layout, or null
  // Per param: its bf16 packing (OpPlan::bf16_params, when the executor runs bf16), or
  // null; may be empty (read it through packed_bf16_of).
  std::vector<const uint16_t*> packed_bf16;
  float* scratch = nullptr;  // [rows][scratch_floats_per_row]
  OpState state;
};

// Param p's bf16 packing, or null: the op then multiplies in fp32.
inline const uint16_t* packed_bf16_of(const OpRun& r, size_t p) {
  return p < r.packed_bf16.size() ? r.packed_bf16[p] : nullptr;
}

// What an op's FLOP count is computed from: the element counts per batch row of its first
// input and its first output (0 where it has none).
struct OpSize {
  uint64_t in = 0;
  uint64_t out = 0;
};

struct OpRegistration {
  OpKind kind;
  Status (*check)(const OpCheck& c);
  Status (*prepare)(const OpNode& op, OpPlan& plan);
  // `first_history_index[r]`: row r's first valid sequence row, or null.
  void (*run)(const OpRun& r, size_t rows, const int* first_history_index);
  // FLOPs of one run for one batch row: 2 per multiply-add of its products (saturating:
  // flops_mul, flops_add), or one per output element for the elementwise kinds.
  uint64_t (*flops)(const OpNode& op, const OpSize& size);
};

// Saturating arithmetic for FLOP counts: a hostile file's sizes cannot wrap a budget.
constexpr uint64_t kFlopsSaturated = ~uint64_t{0};
uint64_t flops_mul(uint64_t a, uint64_t b);
uint64_t flops_add(uint64_t a, uint64_t b);

// The registration of `kind`, or null for a kind this build does not know.
const OpRegistration* op_registration(OpKind kind);

}  // namespace trajrt
