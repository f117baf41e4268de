// GraphExecutor: runs one GraphDef from the model file on a batch of rows.
//
// Every value of the graph gets one buffer of max_rows x (product of its shape)
// floats in an arena; prepare() plans them with ArenaPlanner so values whose
// lifetimes do not overlap share bytes (graph inputs live from before the
// first op until after the last, graph outputs until after the last; op
// scratch lives for its op).
// The caller fills input values (input()), calls run(rows), and reads output
// values (value()). Which ops run and on which values comes from the file;
// each OpKind's scratch, packing and run are its op file's (ops/src/<kind>_op.cpp,
// found through op_registration()); this class plans, binds and sequences them.
//
// Weights: prepare() packs every matrix an op multiplies by into the kernel
// path's layout (KernelTable::pack_linear), once; the file's weights stay as they are.
// With Precision::bf16 the params an op marks bf16 (OpPlan::bf16_params: GRUCell's W_hh)
// are also packed in bf16 (pack_linear_bf16) and the op multiplies by those instead.
//
// Allocation: prepare() allocates its plan tables and packed weights (share_weights_of
// lets executors of one graph share one copy); bind() takes arena memory
// the owner allocated (arena_bytes()); run() allocates nothing.
// Thread-safety: one run() at a time per executor (the arena is its state).
#pragma once

#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

#include "trajrt/arena_planner.h"
#include "trajrt/graph_rewrites.h"
#include "trajrt/kernels/kernel_table.h"
#include "trajrt/model_graph.h"
#include "trajrt/ops/op.h"
#include "trajrt/precision.h"
#include "trajrt/status.h"

namespace trajrt {

// How the rows of a loop share their invariant inputs (the decoder's rows are agents x
// modes or samples): hot[r * hot_per_row + i], i < hot_per_row, are row r's positions of
// the ones in the one-hot input (the latent z, see GruInputHoist::onehot: N one-hot
// blocks for N latents), and rows [group_begin[g], group_begin[g + 1]) hold equal
// values of every other invariant input (one agent's x). Default: nothing shared.
struct LoopRows {
  const int* hot = nullptr;
  const size_t* group_begin = nullptr;  // groups + 1 entries, group_begin[groups] == rows
  size_t groups = 0;
  size_t hot_per_row = 1;
};

class GraphExecutor {
 public:
  // Plans storage for up to `max_rows` rows. Refuses op kinds or shapes it cannot run.
  //
  // `loop_invariant` lists graph inputs that stay fixed across repeated run()s (the
  // decoder step body's z and x): a GRUCell whose input is a Concat of such values and
  // others then keeps W_ih * [invariant part] + b_ih in a buffer computed by begin_loop(),
  // and each run() only multiplies the varying columns (the fed-back action): the
  // rewrite "hoist the constant part of the GRU input out of the step loop".
  // `rewrite = false` runs the graph exactly as written (the reference the rewrite tests compare to).
  // `precision` bf16 runs the ops' bf16 products (see above) where the product's reduction
  // fits the kernel (in <= kMaxBf16Inner), fp32 otherwise; `kernels` must have the bf16
  // product (the caller falls back first: choose_precision).
  Status prepare(const GraphDef& graph, size_t max_rows, const kernels::KernelTable& kernels,
                 const std::vector<int>& loop_invariant = {}, bool rewrite = true,
                 Precision precision = Precision::fp32);
  size_t arena_bytes() const { return arena_bytes_; }
  // Uses `other`'s packed weights instead of this executor's own copy when other was
  // prepared from the same graph with the same kernels and precision and packed the same
  // values (the decoder's workers: one copy of W_hh and the heads for all of them, in the
  // shared caches and memory once). Call between prepare() and bind(); the weights are
  // read-only after prepare, so the executors may run concurrently.
  void share_weights_of(const GraphExecutor& other);
  bool shares_weights_with(const GraphExecutor& other) const { return weights_ == other.weights_; }
  // `arena` must hold arena_bytes() bytes, 64-byte aligned, and outlive the executor's use.
  void bind(unsigned char* arena);

  const GraphDef& graph() const { return *graph_; }
  // Row-major [max_rows][size(v)] storage of value v.
  float* value(int v) const { return values_[static_cast<size_t>(v)]; }
  size_t size(int v) const { return sizes_[static_cast<size_t>(v)]; }
  int input(ValueRole role) const { return graph_->find_input(role); }
  int output(ValueRole role) const { return graph_->find_output(role); }

  // Runs every op on rows [0, rows). `first_history_index[r]` is row r's first valid
  // sequence row (for LSTMs that start there: a packed sequence of rows fhi..T-1, which a
  // bidirectional LSTM reads backward from T-1 down to fhi); may be null when no op needs it.
  void run(size_t rows, const int* first_history_index) { run_ops(rows, first_history_index, 0, graph_->ops.size()); }
  // Runs only ops [begin, end) in order: a caller that computes one op's output itself
  // (the online encoder's per-row ordered Stack) runs the ops before it and those after.
  void run_ops(size_t rows, const int* first_history_index, size_t begin, size_t end);

  // Swaps the buffers of values a and b, graph inputs or outputs of one size (each has a
  // buffer of its own for the whole run): a step body that feeds an output back as the
  // next run's input (the decoder's hidden state) swaps them instead of copying.
  // Allocates nothing; rebinds the ops' operands (a few pointers per op).
  void swap_values(int a, int b);

  // Recomputes the hoisted loop-invariant products for rows [0, rows); call after
  // filling the loop-invariant inputs and before the run()s that use them. With `shared`
  // the one-hot part is a row gather and the rest is computed once per group.
  void begin_loop(size_t rows, const LoopRows& shared = LoopRows());

  // Number of GRUCell inputs hoisted (for inspect and tests).
  size_t hoisted_ops() const { return hoists_.size(); }
  // The rewrites this executor applies (planned from the graph, see graph_rewrites.h).
  const GraphRewrites& rewrites() const { return rewrites_; }

  // Op `op_index`'s state set from outside the graph (op.h, OpState): the online
  // encoder's carried LSTM state (carry_h/carry_c, [rows][hidden] each: the forward
  // direction starts there and writes its final state back) and attention key masks
  // (key_mask, [rows][keys]: a row attends only over the keys present, none present
  // gives a zero output); the decoder's step-0 table (recurrent: a GRUCell takes
  // W_hh h + b_hh from it, [rows][3H]). Null fields (the default): the op runs as written.
  // Setting a field allocates nothing.
  OpState& op_state(size_t op_index) { return runs_[op_index].state; }

  // Plan and bind tables point into this executor: move it, never copy it.
  GraphExecutor() = default;
  GraphExecutor(const GraphExecutor&) = delete;
  GraphExecutor& operator=(const GraphExecutor&) = delete;
  GraphExecutor(GraphExecutor&&) = default;
  GraphExecutor& operator=(GraphExecutor&&) = default;

 private:
  // The phases of prepare().
  void plan_values();
  Status plan_ops();
  void plan_fusions();
  void plan_hoists();
  void pack_matrix(size_t op_index, size_t param, size_t out, size_t in);
  void pack_matrix_bf16(size_t op_index, size_t param);

  const GraphDef* graph_ = nullptr;
  const kernels::KernelTable* k_ = nullptr;
  size_t max_rows_ = 0;
  ArenaPlanner planner_;
  std::vector<size_t> sizes_;        // floats per row, per value
  std::vector<int> value_buffer_;    // planner id per value
  std::vector<int> scratch_buffer_;  // planner id per op (-1: none)
  std::vector<float*> values_;
  size_t arena_bytes_ = 0;
  // Weights re-laid out for the kernels at prepare() (fp32, and the bf16 packings of
  // Precision::bf16 in uint16 words), read-only after it and possibly shared with other
  // executors of the same graph (share_weights_of); offsets per op and param index
  // (SIZE_MAX: not packed).
  struct PackedWeights {
    std::vector<float> fp32;
    std::vector<uint16_t> bf16;
  };
  std::shared_ptr<PackedWeights> weights_;
  std::vector<std::vector<size_t>> packed_offset_;
  Precision precision_ = Precision::fp32;
  std::vector<std::vector<size_t>> packed_bf16_offset_;
  // Per op: its kind's registration and its operands (pointers set by bind()).
  std::vector<const OpRegistration*> regs_;
  std::vector<OpRun> runs_;

  // One hoisted GRUCell input: the Concat segments it reads, invariant or not.
  struct Segment {
    int value;
    size_t width;
    bool invariant;
    size_t packed;  // offset into weights_->fp32 of W_ih's columns for this segment
    bool onehot = false;
    size_t columns = 0;  // one-hot: offset of the same columns transposed, [width][3H]
  };
  struct Hoist {
    size_t op;
    std::vector<Segment> segments;
    int buffer;  // planner id of [max_rows, 3H] W_ih * invariant + b_ih
    float* data = nullptr;
    bool fused_cell = false;            // the varying segment's columns are stored [width][3H] for gru_cell_hoisted
    int group_in = -1, group_out = -1;  // planner ids: [max_rows, widest invariant], [max_rows, 3H]
    float* group_x = nullptr;
    float* group_sum = nullptr;
    GruHoistedInput view;  // what the GRUCell op runs on (its OpState::hoist), bound by bind()
  };
  // One fused sibling-Linear group: stacked packed weights, stacked bias, its output buffer.
  struct Fusion {
    size_t plan;          // index into rewrites_.linear_fusions (an index: executors may be moved)
    size_t packed, bias;  // offsets into weights_->fp32
    int buffer;           // planner id of [max_rows, plan->out]
    float* data = nullptr;
  };
  void run_fusion(const Fusion& f, size_t rows);
  void pack_hoist_segment(const OpNode& op, Segment& seg, size_t offset, bool fused_cell);
  void bind_ops(unsigned char* arena);
  void bind_value_operands();
  GraphRewrites rewrites_;
  std::vector<Fusion> fusions_;
  std::vector<int> fusion_of_op_;  // index into fusions_ at a group's first op, or -1
  std::vector<Hoist> hoists_;
  std::vector<int> hoist_of_op_;        // index into hoists_ or -1
  std::vector<unsigned char> skip_op_;  // Concats whose only reader is hoisted, fused Linears after the first
};

}  // namespace trajrt
