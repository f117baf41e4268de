// GraphExecutor: runs one GraphDef from the model file on a batch of rows.
//
// Every value of the graph gets one buffer of max_rows x (product of its shape)
// floats in an arena; prepare() plans them with ArenaPlanner so values whose
// lifetimes do not overlap share bytes (graph inputs live from before the
// first op until after the last, graph outputs until after the last; op
// scratch lives for its op).
// The caller fills input values (input()), calls run(rows), and reads output
// values (value()). Which ops run and on which values comes from the file;
// this class only implements each OpKind with the kernels of a KernelTable.
//
// Allocation: prepare() allocates its plan tables; bind() takes arena memory
// the owner allocated (arena_bytes()); run() allocates nothing.
// Thread-safety: one run() at a time per executor (the arena is its state).
#pragma once

#include <cstddef>
#include <vector>

#include "trajrt/arena_planner.h"
#include "trajrt/kernels/kernel_table.h"
#include "trajrt/model.h"
#include "trajrt/status.h"

namespace trajrt {

class GraphExecutor {
 public:
  // Plans storage for up to `max_rows` rows. Refuses op kinds or shapes it cannot run.
  Status prepare(const GraphDef& graph, size_t max_rows, const kernels::KernelTable& kernels);
  size_t arena_bytes() const { return arena_bytes_; }
  // `arena` must hold arena_bytes() bytes, 64-byte aligned, and outlive the executor's use.
  void bind(unsigned char* arena);

  const GraphDef& graph() const { return *graph_; }
  // Row-major [max_rows][size(v)] storage of value v.
  float* value(int v) const { return values_[static_cast<size_t>(v)]; }
  size_t size(int v) const { return sizes_[static_cast<size_t>(v)]; }
  int input(ValueRole role) const { return graph_->find_input(role); }
  int output(ValueRole role) const { return graph_->find_output(role); }

  // Runs every op on rows [0, rows). `first_history_index[r]` is row r's first valid
  // sequence row (for LSTMs that start there); may be null when no op needs it.
  void run(size_t rows, const int* first_history_index);

 private:
  void run_op(const OpNode& op, size_t op_index, size_t rows, const int* fhi);
  void run_lstm(const OpNode& op, const LstmAttrs& a, float* scratch, size_t rows, const int* fhi);

  const GraphDef* graph_ = nullptr;
  const kernels::KernelTable* k_ = nullptr;
  size_t max_rows_ = 0;
  ArenaPlanner planner_;
  std::vector<size_t> sizes_;          // floats per row, per value
  std::vector<int> value_buffer_;      // planner id per value
  std::vector<int> scratch_buffer_;    // planner id per op (-1: none)
  std::vector<float*> values_;
  std::vector<float*> scratch_;
  size_t arena_bytes_ = 0;
};

}  // namespace trajrt
