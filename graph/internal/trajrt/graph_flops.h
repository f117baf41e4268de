// FLOP counts of a model's graphs, from the op files' counts (OpRegistration::flops: 2 per
// multiply-add, one per element of the elementwise kinds), in saturating arithmetic.
//
// Two views of the same graphs:
//  * as written (graph_flops): what model_budget.h's limits hold a file to;
//  * as the runtime runs them after its load-time rewrites (executed_flops,
//    graph_rewrites.h): the GRU input's loop-invariant part once per agent (the one-hot z a
//    gather: one add per element), only the varying columns per step, and step 0's
//    recurrent product from the step-0 tables (one product per agent, a gather per row).
//    This is the FLOP count a call's floor is computed from (`trajrt bench`'s floor_us).
#pragma once

#include <cstdint>

#include "trajrt/model_graph.h"

namespace trajrt {

class Model;

// Element count of a value (saturating); a dynamic (-1) dim counts as `sequence`.
uint64_t value_elements(const ValueDef& v, uint64_t sequence);
// One op's FLOPs for one batch row; a dynamic (-1) dim counts as `sequence`.
uint64_t op_flops(const GraphDef& g, const OpNode& op, uint64_t sequence);
// Every op of `g`, as written, for one batch row.
uint64_t graph_flops(const GraphDef& g, uint64_t sequence);

struct ExecutedFlops {
  uint64_t per_agent = 0;  // once per predicted agent: encoder (and initializer), the hoisted per-agent products
  uint64_t per_row = 0;    // per decoded row (a mode or a sample): decoder_initial and the horizon's steps
  // A call that decodes `rows` rows for each of `agents` agents of this type.
  uint64_t per_call(uint64_t agents, uint64_t rows) const;
};

ExecutedFlops executed_flops(const Model& model, const AgentModel& agent);

}  // namespace trajrt
