#include "trajrt/model_budget.h"

#include <algorithm>

#include "trajrt/graph_flops.h"
#include "trajrt/model_graph.h"
#include "trajrt/ops/op.h"

namespace trajrt {
namespace {

constexpr uint64_t kSaturated = kFlopsSaturated;
uint64_t mul(uint64_t a, uint64_t b) { return flops_mul(a, b); }
uint64_t add(uint64_t a, uint64_t b) { return flops_add(a, b); }

struct GraphCost {
  uint64_t bytes = 0;
  uint64_t flops = 0;
};

uint64_t u(int v) { return v < 0 ? 0 : static_cast<uint64_t>(v); }

GraphCost graph_cost(const GraphDef& g, uint64_t sequence) {
  GraphCost c;
  for (const ValueDef& v : g.values) c.bytes = add(c.bytes, mul(value_elements(v, sequence), sizeof(float)));
  c.flops = graph_flops(g, sequence);  // graph_flops.h: the op files' counts
  return c;
}

}  // namespace

ModelBudget agent_budget(const Model& model, const AgentModel& a) {
  const Hyperparameters& h = model.hyperparameters;
  const uint64_t sequence = u(h.maximum_history_length) + 1;
  const uint64_t modes = static_cast<uint64_t>(std::max<int64_t>(1, joint_latent_modes(h.latent_n, h.latent_k)));
  GraphCost once = graph_cost(a.encoder, sequence);
  if (a.dynamics.initializer) {
    const GraphCost init = graph_cost(*a.dynamics.initializer, sequence);
    once = {add(once.bytes, init.bytes), add(once.flops, init.flops)};
  }
  const GraphCost first = graph_cost(a.decoder_initial, sequence), step = graph_cost(a.decoder_step, sequence);
  const uint64_t per_mode_flops = add(first.flops, mul(u(h.prediction_horizon), step.flops));
  ModelBudget b;
  b.agent_type = a.node_type;
  b.bytes_per_agent = add(once.bytes, mul(modes, add(first.bytes, step.bytes)));
  b.flops_per_agent = add(once.flops, mul(modes, per_mode_flops));
  b.flops_per_agent_one_mode = add(once.flops, per_mode_flops);
  return b;
}

ModelBudget compute_model_budget(const Model& model) {
  ModelBudget most;
  for (const AgentModel& a : model.graph().agents) {
    const ModelBudget b = agent_budget(model, a);
    if (most.agent_type.empty() || b.flops_per_agent > most.flops_per_agent) most = b;
  }
  return most;
}

Status check_model_budget(const Model& model, const LoadOptions& options) {
  for (const AgentModel& a : model.graph().agents)
    TRAJRT_RETURN_IF_ERROR(check_model_budget(agent_budget(model, a), options));
  return Status::Ok();
}

Status check_model_budget(const ModelBudget& b, const LoadOptions& options) {
  auto figure = [](uint64_t v) { return v == kSaturated ? std::string("more than 2^64") : std::to_string(v); };
  const uint64_t max_bytes = std::min(options.max_bytes_per_agent, ModelBudget::kMaxBytesPerAgent);
  const uint64_t max_flops = std::min(options.max_flops_per_agent, ModelBudget::kMaxFlopsPerAgent);
  if (b.bytes_per_agent > max_bytes)
    return Status::CapacityExceeded("agent type '" + b.agent_type + "' declares " + figure(b.bytes_per_agent) +
                                    " value bytes per predicted agent (all joint modes); the limit is " +
                                    std::to_string(max_bytes) + " (LoadOptions::max_bytes_per_agent)");
  if (b.flops_per_agent > max_flops)
    return Status::CapacityExceeded("agent type '" + b.agent_type + "' declares " + figure(b.flops_per_agent) +
                                    " FLOPs per predicted agent (all joint modes); the limit is " +
                                    std::to_string(max_flops) + " (LoadOptions::max_flops_per_agent)");
  return Status::Ok();
}

}  // namespace trajrt
