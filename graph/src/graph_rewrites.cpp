#include "trajrt/graph_rewrites.h"

#include <algorithm>

namespace trajrt {
namespace {

size_t floats(const ValueDef& v) {
  size_t n = 1;
  for (int d : v.shape) n *= static_cast<size_t>(std::max(d, 0));
  return n;
}

}  // namespace

std::vector<int> decoder_loop_invariants(const GraphDef& step) {
  std::vector<int> out;
  for (ValueRole role : {ValueRole::LatentSample, ValueRole::Condition})
    if (int v = step.find_input(role); v >= 0) out.push_back(v);
  return out;
}

GraphRewrites plan_rewrites(const GraphDef& g, const std::vector<int>& loop_invariant) {
  GraphRewrites rw;
  const size_t nv = g.values.size(), nops = g.ops.size();
  std::vector<int> producer(nv, -1), readers(nv, 0);
  for (size_t i = 0; i < nops; ++i) {
    for (int v : g.ops[i].outputs) producer[static_cast<size_t>(v)] = static_cast<int>(i);
    for (int v : g.ops[i].inputs) ++readers[static_cast<size_t>(v)];
  }
  for (int v : g.outputs) ++readers[static_cast<size_t>(v)];
  auto vector_value = [&](int v) { return g.values[static_cast<size_t>(v)].shape.size() == 1; };

  // The log_pis head of a one-component GMM, when only the graph output reads it.
  std::vector<bool> taken(nops, false);
  if (const int lp = g.find_output(ValueRole::GmmLogPis); lp >= 0) {
    const int p = producer[static_cast<size_t>(lp)];
    if (p >= 0 && g.ops[static_cast<size_t>(p)].kind == OpKind::Linear &&
        floats(g.values[static_cast<size_t>(lp)]) == 1 && readers[static_cast<size_t>(lp)] == 1) {
      rw.unread_heads.push_back(static_cast<size_t>(p));
      taken[static_cast<size_t>(p)] = true;  // not fused either
    }
  }

  // Sibling Linears on one vector value.
  for (size_t i = 0; i < nops; ++i) {
    const OpNode& op = g.ops[i];
    if (taken[i] || op.kind != OpKind::Linear || !vector_value(op.inputs[0])) continue;
    const auto& a = std::get<LinearAttrs>(op.attrs);
    LinearFusion f{{i}, op.inputs[0], static_cast<size_t>(a.in_features), static_cast<size_t>(a.out_features)};
    for (size_t j = i + 1; j < nops; ++j) {
      const OpNode& other = g.ops[j];
      if (taken[j] || other.kind != OpKind::Linear || other.inputs[0] != f.input) continue;
      const auto& b = std::get<LinearAttrs>(other.attrs);
      if (static_cast<size_t>(b.in_features) != f.in ||
          f.out + static_cast<size_t>(b.out_features) > kMaxFusedLinearOutputs)
        continue;
      f.ops.push_back(j);
      f.out += static_cast<size_t>(b.out_features);
    }
    if (f.ops.size() < 2) continue;
    for (size_t j : f.ops) taken[j] = true;
    rw.linear_fusions.push_back(std::move(f));
  }

  // GRU input hoisting.
  auto invariant = [&](int v) {
    return std::find(loop_invariant.begin(), loop_invariant.end(), v) != loop_invariant.end();
  };
  for (size_t i = 0; i < nops && !loop_invariant.empty(); ++i) {
    const OpNode& op = g.ops[i];
    if (op.kind != OpKind::GRUCell) continue;
    const int in = op.inputs[0];
    const int c = producer[static_cast<size_t>(in)];
    if (c < 0 || g.ops[static_cast<size_t>(c)].kind != OpKind::Concat || readers[static_cast<size_t>(in)] != 1)
      continue;
    const OpNode& cat = g.ops[static_cast<size_t>(c)];
    GruInputHoist h;
    h.op = i;
    h.concat = static_cast<size_t>(c);
    bool vectors = true, any_invariant = false;
    size_t varying = 0, varying_width = 0;
    for (int v : cat.inputs) {
      vectors = vectors && vector_value(v);
      h.segments.push_back(v);
      h.invariant.push_back(invariant(v));
      h.onehot.push_back(invariant(v) && g.values[static_cast<size_t>(v)].role == ValueRole::LatentSample);
      any_invariant = any_invariant || invariant(v);
      if (!invariant(v)) ++varying, varying_width += floats(g.values[static_cast<size_t>(v)]);
    }
    if (!vectors || !any_invariant) continue;
    h.fused_cell = varying == 1 && varying_width <= kMaxFusedGruInputs;
    rw.gru_hoists.push_back(std::move(h));
  }
  return rw;
}

std::vector<std::string> GraphRewrites::describe(const GraphDef& g) const {
  std::vector<std::string> lines;
  auto name = [&](int v) { return g.values[static_cast<size_t>(v)].name; };
  for (size_t i : unread_heads)
    lines.push_back("skip Linear [" + std::to_string(i) + "]: " + name(g.ops[i].outputs[0]) +
                    " of a one-component GMM is not read (its weight is 1)");
  for (const LinearFusion& f : linear_fusions) {
    std::string ops;
    for (size_t i : f.ops) ops += (ops.empty() ? "[" : ", [") + std::to_string(i) + "]";
    lines.push_back("fuse Linear " + ops + " on " + name(f.input) + " into one [" + std::to_string(f.out) + "," +
                    std::to_string(f.in) + "] product");
  }
  for (const GruInputHoist& h : gru_hoists) {
    std::string inv, var;
    for (size_t s = 0; s < h.segments.size(); ++s) {
      std::string& list = h.invariant[s] ? inv : var;
      list += (list.empty() ? "" : ", ") + name(h.segments[s]);
    }
    std::string how;
    for (size_t s = 0; s < h.segments.size(); ++s)
      if (h.invariant[s])
        how += std::string(how.empty() ? "" : ", ") + name(h.segments[s]) +
               (h.onehot[s] ? " one-hot: a row gather" : " once per agent");
    lines.push_back("hoist W_ih*[" + inv + "] of GRUCell [" + std::to_string(h.op) + "] out of the step loop (" + how +
                    "); per step only [" + var + "]" + (h.fused_cell ? ", formed inside the cell kernel" : "") +
                    "; Concat [" + std::to_string(h.concat) + "] skipped");
  }
  return lines;
}

Step0Table plan_step0_table(const GraphDef& initial, const GraphDef& step) {
  Step0Table t;
  const int h0 = initial.find_output(ValueRole::DecoderHidden), h = step.find_input(ValueRole::DecoderHidden);
  const int z = initial.find_input(ValueRole::LatentSample), x = initial.find_input(ValueRole::Condition);
  if (h0 < 0 || h < 0 || z < 0) return t;
  auto producer = [&](int value) {
    for (size_t i = 0; i < initial.ops.size(); ++i)
      for (int v : initial.ops[i].outputs)
        if (v == value) return static_cast<int>(i);
    return -1;
  };
  const int linear = producer(h0);
  if (linear < 0 || initial.ops[static_cast<size_t>(linear)].kind != OpKind::Linear ||
      !std::get<LinearAttrs>(initial.ops[static_cast<size_t>(linear)].attrs).bias)
    return t;
  const int concat = producer(initial.ops[static_cast<size_t>(linear)].inputs[0]);
  if (concat < 0 || initial.ops[static_cast<size_t>(concat)].kind != OpKind::Concat) return t;
  for (int v : initial.ops[static_cast<size_t>(concat)].inputs) {
    if (v != z && v != x) return t;  // only z and x: anything else varies per row
    t.segments.push_back(v);
    t.is_z.push_back(v == z);
  }
  int gru = -1;
  for (size_t i = 0; i < step.ops.size(); ++i)
    if (step.ops[i].kind == OpKind::GRUCell && step.ops[i].inputs.size() > 1 && step.ops[i].inputs[1] == h) {
      if (gru >= 0) return t;  // one recurrent cell reads h
      gru = static_cast<int>(i);
    }
  if (gru < 0) return t;
  t.applies = true;
  t.initial_linear = static_cast<size_t>(linear);
  t.step_gru = static_cast<size_t>(gru);
  return t;
}

std::string Step0Table::describe() const {
  if (!applies) return {};
  return "step 0: W_hh*h0 + b_hh of GRUCell [" + std::to_string(step_gru) + "] from tables (W_hh*W_0 rows of z " +
         "gathered per row, W_hh*W_0x * x once per agent; decoder_initial Linear [" + std::to_string(initial_linear) +
         "] is h0 = W_0*[z, x] + b_0)";
}

}  // namespace trajrt
