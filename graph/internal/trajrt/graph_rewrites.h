// Graph rewrites applied at load: which ones a graph gets is decided here, from the
// graph alone, so `trajrt inspect` prints exactly what GraphExecutor will run. The
// executor carries them out (runtime/src/graph_executor.cpp); each keeps the graph's
// output unchanged up to float rounding (tests/runtime/graph_rewrites_test.cpp).
//
// * Linear fusion: sibling Linear ops reading the same vector (the decoder's four GMM
//   heads) run as one product of their stacked weights, so the six head outputs cost
//   one narrow panel instead of four padded ones.
// * GRU input hoisting: a GRUCell whose input is a Concat of loop-invariant values
//   (z and x over the decoder's steps) and others keeps W_ih·[invariant] + b_ih from
//   before the loop; each step multiplies only the varying columns (the fed-back
//   action). When those are a single value of at most kMaxFusedGruInputs columns, the
//   step's W_ih part is formed inside the GRU cell kernel (no gi written to memory).
//   Within the hoist, the one-hot z is a row gather of W_z (no product) and W_x·x is
//   computed once per agent and shared by that agent's modes or samples.
// * Step-0 recurrent term from tables (across decoder_initial and decoder_step): with
//   h0 = W_0·[z; x] + b_0, the first step's W_hh·h0 + b_hh is T[z] + U·x + c with
//   T = W_hh·W_0z, U = W_hh·W_0x, c = W_hh·b_0 + b_hh precomputed at load: one gather
//   per row and one product per agent instead of a recurrent product per row.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "trajrt/model_graph.h"

namespace trajrt {

constexpr size_t kMaxFusedGruInputs = 4;
constexpr size_t kMaxFusedLinearOutputs = 64;

struct LinearFusion {
  std::vector<size_t> ops;  // execution order; runs at ops[0], the others are skipped
  int input = -1;
  size_t in = 0, out = 0;  // out: the stacked rows
};

struct GruInputHoist {
  size_t op = 0;                // the GRUCell
  size_t concat = 0;            // the Concat feeding it (skipped: nothing else reads it)
  std::vector<int> segments;    // the Concat's inputs, in order
  std::vector<bool> invariant;  // per segment
  std::vector<bool> onehot;     // per segment: the latent z (one-hot in this model family)
  bool fused_cell = false;      // the single varying segment is folded into the cell kernel
};

struct GraphRewrites {
  std::vector<LinearFusion> linear_fusions;
  std::vector<GruInputHoist> gru_hoists;
  // Linears skipped because what they compute is never read: the log_pis head of a
  // one-component GMM (the only component's weight is 1 whatever the head gives; the
  // runtime supports one component, and reads no log_pis). The output keeps the zeros it
  // starts with, log 1.
  std::vector<size_t> unread_heads;

  bool empty() const { return linear_fusions.empty() && gru_hoists.empty() && unread_heads.empty(); }
  // One line per rewrite, for inspect.
  std::vector<std::string> describe(const GraphDef& g) const;
};

// `loop_invariant`: graph inputs that stay fixed across repeated runs of the graph.
GraphRewrites plan_rewrites(const GraphDef& g, const std::vector<int>& loop_invariant);

struct Step0Table {
  bool applies = false;
  size_t initial_linear = 0;  // the Linear of decoder_initial producing h0
  std::vector<int> segments;  // its Concat's inputs in order (decoder_initial values: z or x)
  std::vector<bool> is_z;     // per segment
  size_t step_gru = 0;        // the GRUCell of decoder_step reading h
  std::string describe() const;
};
Step0Table plan_step0_table(const GraphDef& initial, const GraphDef& step);

// The decoder step body's loop-invariant inputs: the latent z and the condition x.
std::vector<int> decoder_loop_invariants(const GraphDef& step);

}  // namespace trajrt
