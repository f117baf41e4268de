// DecoderStep0: the decoder's step-0 recurrent term W_hh·h0 + b_hh as tables
// (graph_rewrites.h, Step0Table), per agent type. h0 = W_0·[z; x] + b_0 with z one-hot,
// so W_hh·h0 + b_hh = T[z] + U·x + c: a gather per row plus one product per agent.
//
// Built once per predictor (or online encoder) at create, before any worker runs, and
// shared read-only by all its DecoderRollouts: nothing writes it after build_decoder_step0
// returns, so the workers read it concurrently without locks.
//
// Cost: (3H x H) x (H x in0) multiply-adds per agent type, in double; allocates the tables.
#pragma once

#include <vector>

#include "agent_runtime.h"

namespace trajrt::detail {

struct Step0Term {
  bool on = false;  // the decoder has the pattern (else step 0 runs the GRU as every step)
  size_t gru_op = 0, X = 0;
  std::vector<float> table_z;   // [N*K][3H]: W_hh·W_0z, transposed for the row gather
  std::vector<float> packed_x;  // W_hh·W_0x, [3H][X] in the kernel path's packed layout
  std::vector<float> bias;      // [3H]: W_hh·b_0 + b_hh
};

// Per agent type, in the order of `agents`.
using DecoderStep0 = std::vector<Step0Term>;

Step0Term build_step0_term(const AgentModel& def, const kernels::KernelTable& kernels);
DecoderStep0 build_decoder_step0(const std::vector<AgentRuntime>& agents, const kernels::KernelTable& kernels);

}  // namespace trajrt::detail
