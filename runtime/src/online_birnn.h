// OnlineBiRnn: the bi-rnn edge influence in the incremental online mode.
//
// What the original's online node model does (OnlineMultimodalGenerativeCVAE, the source
// in trajectron/model/online/online_mgcvae.py; no golden exists for it): it keeps
// `edge_types`, a collections.Counter of neighbour counts per edge type. update_graph adds
// the counts of new neighbours (a type not in the Counter goes to the END of its order) and
// subtracts those of removed neighbours (`-=` drops a type whose count reaches 0; if it gets
// a neighbour again it is appended anew). Each step the node encodes its edge types in the
// Counter's order, stacks the encodings along the sequence axis (torch.stack(dim=1)) and runs
// the bidirectional edge-influence LSTM over them from a zero state; with no edge type the
// influence is zeros (encode_total_edge_influence).
//
// Here, per tracked agent: its edge types in that order. The set is the one the other
// combines use (an edge type with a connected neighbour now, OnlineEncoder's
// edge_present). Types that get neighbours at the same step are appended in the model's
// edge-type order: the original iterates a Python set of node types there, whose order
// follows the per-process string hash seed, so it has no fixed order to follow.
// Each step, row b's n types' encodings are written right-aligned into the model's Stack
// output [E, D] (rows E - n..E - 1, the rest zero) and the bi-rnn LSTM op reads that as a
// packed sequence from first index E - n: the offline op, forward over the n encodings and
// backward from the last down to the first; n = 0 leaves its state zero, so the influence
// is zeros as in the original.
//
// Allocation: prepare() only. Thread-safety: as the OnlineEncoder that owns it.
#pragma once

#include <cstddef>
#include <vector>

#include "graph_executor.h"
#include "trajrt/model_graph.h"
#include "trajrt/status.h"

namespace trajrt::detail {

class OnlineBiRnn {
 public:
  // In the one-step encoder graph `g`, LSTM op `lstm_op` reads the output of Stack op
  // `stack_op`, whose input k is the encoding of edge type stack_edge[k] (of `n_edges`).
  // Makes that LSTM read a packed sequence. `max_slots`: tracked agents.
  Status prepare(GraphDef& g, size_t stack_op, size_t lstm_op, const std::vector<int>& stack_edge, size_t n_edges,
                 size_t max_rows, size_t max_slots);
  bool active() const { return active_; }
  size_t stack_op() const { return stack_op_; }

  // Tracked agent `slot` starts (no edge types yet).
  void reset(size_t slot) { count_[slot] = 0; }
  // Batch row `row` is tracked agent `slot`; present[e] != 0 for the model edge types e with
  // a connected neighbour now. Updates the slot's order as the Counter does and takes it
  // for the row.
  void update(size_t slot, size_t row, const unsigned char* present);
  // After the ops before the Stack ran on `ex`: writes every row's sequence into the Stack
  // output. Then run the ops from the Stack's successor on with first_index().
  void gather(GraphExecutor& ex, size_t rows) const;
  const int* first_index() const { return first_.data(); }
  // Tracked agent `slot`'s edge types in order (count(slot) of them).
  const unsigned char* order(size_t slot) const { return &order_[slot * E_]; }
  size_t count(size_t slot) const { return count_[slot]; }

 private:
  bool active_ = false;
  size_t stack_op_ = 0;
  size_t E_ = 0, D_ = 0;                  // stacked encodings, width of one
  int seq_ = -1;                          // the Stack output value
  std::vector<int> encoding_;             // per model edge type: its Stack input value, -1: none
  std::vector<unsigned char> order_;      // [max_slots][E]: edge types in the Counter's order
  std::vector<unsigned char> count_;      // [max_slots]
  std::vector<unsigned char> row_order_;  // [max_rows][E]: this step's order of each row
  std::vector<int> first_;                // [max_rows]: E - count
};

}  // namespace trajrt::detail
