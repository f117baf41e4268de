#include "trajrt/graph_flops.h"

#include <algorithm>

#include "trajrt/graph_rewrites.h"
#include "trajrt/model.h"
#include "trajrt/ops/op.h"

namespace trajrt {
namespace {

uint64_t mul(uint64_t a, uint64_t b) { return flops_mul(a, b); }
uint64_t add(uint64_t a, uint64_t b) { return flops_add(a, b); }
uint64_t u(int v) { return v < 0 ? 0 : static_cast<uint64_t>(v); }

uint64_t width(const GraphDef& g, int v) { return value_elements(g.values[static_cast<size_t>(v)], 1); }

// The decoder step as the executor runs it after GRU input hoisting (graph_rewrites.h):
// per row and step, and what the hoists add once per agent and once per row.
struct StepCost {
  uint64_t per_step = 0, per_agent = 0, per_row = 0;
};

StepCost hoisted_step_cost(const GraphDef& step, uint64_t latents) {
  const GraphRewrites rw = plan_rewrites(step, decoder_loop_invariants(step));
  std::vector<const GruInputHoist*> hoist_of(step.ops.size(), nullptr);
  std::vector<bool> skipped(step.ops.size(), false);
  for (const GruInputHoist& h : rw.gru_hoists) hoist_of[h.op] = &h, skipped[h.concat] = true;
  for (size_t i : rw.unread_heads) skipped[i] = true;
  StepCost c;
  for (size_t i = 0; i < step.ops.size(); ++i) {
    const OpNode& op = step.ops[i];
    if (skipped[i]) continue;
    const GruInputHoist* h = hoist_of[i];
    if (!h) {
      c.per_step = add(c.per_step, op_flops(step, op, 1));
      continue;
    }
    const uint64_t H = u(std::get<GruCellAttrs>(op.attrs).hidden_size), H3 = mul(3, H);
    uint64_t varying = 0;
    for (size_t s = 0; s < h->segments.size(); ++s) {
      const uint64_t w = width(step, h->segments[s]);
      if (!h->invariant[s])
        varying = add(varying, w);
      else if (h->onehot[s])
        c.per_row = add(c.per_row, mul(H3, latents));  // the gather: one add per element per one
      else
        c.per_agent = add(c.per_agent, mul(mul(2, H3), w));  // W_ih·x once per agent
    }
    c.per_step = add(c.per_step, mul(mul(2, H3), add(varying, H)));
  }
  return c;
}

// Step 0's W_hh·h0 + b_hh from the step-0 tables: what it saves per row (the recurrent
// product), and what it costs per agent (U·x) and per row (the gather of T[z]).
struct Step0Cost {
  uint64_t saved_per_row = 0, per_agent = 0, per_row = 0;
};

Step0Cost step0_cost(const GraphDef& initial, const GraphDef& step, uint64_t latents) {
  const Step0Table t = plan_step0_table(initial, step);
  Step0Cost c;
  if (!t.applies) return c;
  const uint64_t H3 = mul(3, u(std::get<GruCellAttrs>(step.ops[t.step_gru].attrs).hidden_size));
  const uint64_t H = H3 / 3;
  uint64_t X = 0;
  for (size_t s = 0; s < t.segments.size(); ++s)
    if (!t.is_z[s]) X = add(X, width(initial, t.segments[s]));
  c.saved_per_row = mul(mul(2, H3), H);
  c.per_agent = mul(mul(2, H3), X);
  c.per_row = mul(H3, latents);
  return c;
}

}  // namespace

uint64_t value_elements(const ValueDef& v, uint64_t sequence) {
  uint64_t n = 1;
  for (int d : v.shape) n = mul(n, d < 0 ? sequence : static_cast<uint64_t>(d));
  return n;
}

uint64_t op_flops(const GraphDef& g, const OpNode& op, uint64_t sequence) {
  auto value = [&](int i) -> const ValueDef& { return g.values[static_cast<size_t>(i)]; };
  OpSize size;
  size.out = op.outputs.empty() ? 0 : value_elements(value(op.outputs[0]), sequence);
  size.in = op.inputs.empty() ? 0 : value_elements(value(op.inputs[0]), sequence);
  const OpRegistration* reg = op_registration(op.kind);
  return reg ? reg->flops(op, size) : size.out;
}

uint64_t graph_flops(const GraphDef& g, uint64_t sequence) {
  uint64_t flops = 0;
  for (const OpNode& op : g.ops) flops = add(flops, op_flops(g, op, sequence));
  return flops;
}

uint64_t ExecutedFlops::per_call(uint64_t agents, uint64_t rows) const {
  return mul(agents, add(per_agent, mul(rows, per_row)));
}

ExecutedFlops executed_flops(const Model& model, const AgentModel& a) {
  const Hyperparameters& h = model.hyperparameters;
  const uint64_t sequence = u(h.maximum_history_length) + 1, latents = std::max<uint64_t>(1, u(h.latent_n));
  ExecutedFlops f;
  f.per_agent = graph_flops(a.encoder, sequence);
  if (a.dynamics.initializer) f.per_agent = add(f.per_agent, graph_flops(*a.dynamics.initializer, sequence));
  const StepCost step = hoisted_step_cost(a.decoder_step, latents);
  const Step0Cost first = step0_cost(a.decoder_initial, a.decoder_step, latents);
  f.per_agent = add(f.per_agent, add(step.per_agent, first.per_agent));
  const uint64_t steps = mul(u(h.prediction_horizon), step.per_step);
  f.per_row = add(graph_flops(a.decoder_initial, sequence), add(step.per_row, first.per_row));
  f.per_row = add(f.per_row, steps - std::min(steps, first.saved_per_row));
  return f;
}

}  // namespace trajrt
