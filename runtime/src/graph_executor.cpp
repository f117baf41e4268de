#include "graph_executor.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace trajrt {
namespace {

size_t product(const std::vector<int>& shape) {
  size_t n = 1;
  for (int d : shape) n *= static_cast<size_t>(std::max(d, 0));
  return n;
}

size_t last_dim(const std::vector<int>& shape) { return shape.empty() ? 1 : static_cast<size_t>(shape.back()); }

const char* kind_name(OpKind k) { return fb::EnumNameOpKind(k); }

}  // namespace

Status GraphExecutor::prepare(const GraphDef& graph, size_t max_rows, const kernels::KernelTable& kernels,
                              const std::vector<int>& loop_invariant, bool rewrite) {
  graph_ = &graph;
  k_ = &kernels;
  max_rows_ = max_rows;
  rewrites_ = rewrite ? plan_rewrites(graph, loop_invariant) : GraphRewrites{};
  planner_ = ArenaPlanner(64);
  const size_t nv = graph.values.size(), nops = graph.ops.size();
  sizes_.resize(nv);
  for (size_t v = 0; v < nv; ++v) sizes_[v] = product(graph.values[v].shape);

  // Lifetimes in op steps: inputs are live from step -1.
  std::vector<int> first(nv, -2), last(nv, -2);
  for (int v : graph.inputs) first[static_cast<size_t>(v)] = -1;
  for (size_t i = 0; i < nops; ++i) {
    for (int v : graph.ops[i].outputs)
      if (first[static_cast<size_t>(v)] == -2) first[static_cast<size_t>(v)] = static_cast<int>(i);
    for (int v : graph.ops[i].inputs) last[static_cast<size_t>(v)] = static_cast<int>(i);
  }
  // Inputs and outputs stay live across the whole run: callers fill inputs once and run a
  // step body repeatedly (the decoder), and read inputs back afterwards.
  for (int v : graph.outputs) last[static_cast<size_t>(v)] = static_cast<int>(nops);
  for (int v : graph.inputs) last[static_cast<size_t>(v)] = static_cast<int>(nops);
  // A fused Linear group writes all its outputs when its first op runs.
  for (const LinearFusion& f : rewrites_.linear_fusions)
    for (size_t i : f.ops)
      for (int v : graph.ops[i].outputs) first[static_cast<size_t>(v)] = static_cast<int>(f.ops[0]);

  value_buffer_.assign(nv, -1);
  for (size_t v = 0; v < nv; ++v) {
    if (first[v] == -2) continue;  // never produced nor an input: unused
    const int lo = first[v] + 1, hi = std::max(last[v], first[v]) + 1;  // shift so inputs start at 0
    value_buffer_[v] = planner_.add_buffer(sizes_[v] * max_rows * sizeof(float), lo, hi);
  }

  scratch_buffer_.assign(nops, -1);
  for (size_t i = 0; i < nops; ++i) {
    const OpNode& op = graph.ops[i];
    size_t floats = 0;
    switch (op.kind) {
      case OpKind::Linear: case OpKind::Concat: case OpKind::Relu: case OpKind::LeakyRelu: case OpKind::Tanh:
      case OpKind::Scale: case OpKind::Conv2d: case OpKind::Flatten: case OpKind::Stack:
        break;
      case OpKind::LSTM: {
        const auto& a = std::get<LstmAttrs>(op.attrs);
        const size_t H = static_cast<size_t>(a.hidden_size);
        floats = max_rows * (4 * H + 4 * H + 1);
        break;
      }
      case OpKind::GRUCell: {
        const auto& a = std::get<GruCellAttrs>(op.attrs);
        floats = max_rows * 6 * static_cast<size_t>(a.hidden_size);
        break;
      }
      case OpKind::AdditiveAttention: {
        const auto& a = std::get<AttentionAttrs>(op.attrs);
        floats = max_rows * (2 * static_cast<size_t>(a.hidden_size) + op.inputs.size());
        break;
      }
      default:
        return Status::Unsupported("graph '" + graph.name + "': op '" + op.name + "' of kind " +
                                   kind_name(op.kind) + " is not implemented by this runtime");
    }
    if (floats) scratch_buffer_[i] = planner_.add_buffer(floats * sizeof(float), static_cast<int>(i) + 1,
                                                         static_cast<int>(i) + 1);
  }
  // Pack every weight matrix the ops multiply by.
  packed_storage_.clear();
  packed_offset_.assign(nops, {});
  for (size_t i = 0; i < nops; ++i) {
    const OpNode& op = graph.ops[i];
    packed_offset_[i].assign(op.params.size(), 0);
    auto matrix = [&](size_t param) {
      const TensorView* t = op.params[param];
      pack_matrix(i, param, static_cast<size_t>(t->shape[0]), t->size / static_cast<size_t>(t->shape[0]));
    };
    switch (op.kind) {
      case OpKind::Linear: matrix(0); break;
      case OpKind::GRUCell: matrix(0); matrix(1); break;
      case OpKind::AdditiveAttention: matrix(0); matrix(1); break;
      case OpKind::LSTM:
        for (size_t d = 0; d < op.params.size(); d += 4) matrix(d), matrix(d + 1);
        break;
      default: break;
    }
  }
  // Rewrites planned by plan_rewrites() (graph_rewrites.h): fused sibling Linears...
  fusions_.clear();
  fusion_of_op_.assign(nops, -1);
  skip_op_.assign(nops, 0);
  for (size_t fi = 0; fi < rewrites_.linear_fusions.size(); ++fi) {
    const LinearFusion& f = rewrites_.linear_fusions[fi];
    Fusion fu{fi, packed_storage_.size(), 0, -1};
    std::vector<float> stacked, bias(f.out, 0.f);
    size_t row = 0;
    for (size_t i : f.ops) {
      const OpNode& op = graph.ops[i];
      const TensorView* W = op.params[0];
      stacked.insert(stacked.end(), W->data, W->data + W->size);
      const size_t o = static_cast<size_t>(std::get<LinearAttrs>(op.attrs).out_features);
      if (std::get<LinearAttrs>(op.attrs).bias) std::copy(op.params[1]->data, op.params[1]->data + o, bias.begin() + static_cast<long>(row));
      row += o;
      if (i != f.ops[0]) skip_op_[i] = 1;
    }
    packed_storage_.resize(fu.packed + k_->packed_floats(f.out, f.in));
    k_->pack_linear(stacked.data(), f.out, f.in, packed_storage_.data() + fu.packed);
    fu.bias = packed_storage_.size();
    packed_storage_.insert(packed_storage_.end(), bias.begin(), bias.end());
    const int at = static_cast<int>(f.ops[0]) + 1;
    fu.buffer = planner_.add_buffer(max_rows * f.out * sizeof(float), at, at);
    fusion_of_op_[f.ops[0]] = static_cast<int>(fusions_.size());
    fusions_.push_back(fu);
  }
  // ... and the loop-invariant part of GRUCell inputs hoisted (see the header).
  hoists_.clear();
  hoist_of_op_.assign(nops, -1);
  for (const GruInputHoist& plan : rewrites_.gru_hoists) {
    const OpNode& op = graph.ops[plan.op];
    const auto& a = std::get<GruCellAttrs>(op.attrs);
    const size_t H3 = 3 * static_cast<size_t>(a.hidden_size), in_size = static_cast<size_t>(a.input_size);
    Hoist h;
    h.op = plan.op;
    h.fused_cell = plan.fused_cell && static_cast<size_t>(a.hidden_size) <= kernels::kMaxHoistedGruHidden;
    size_t offset = 0, widest = 0;
    std::vector<float> columns;
    for (size_t si = 0; si < plan.segments.size(); ++si) {
      const int v = plan.segments[si];
      Segment seg{v, sizes_[static_cast<size_t>(v)], plan.invariant[si], packed_storage_.size()};
      const float* W = op.params[0]->data;
      if (plan.onehot[si]) {
        // For the row gather: the columns transposed, [width][3H].
        seg.onehot = true;
        seg.columns = packed_storage_.size();
        packed_storage_.resize(seg.columns + seg.width * H3);
        float* dst = packed_storage_.data() + seg.columns;
        for (size_t r = 0; r < H3; ++r)
          for (size_t col = 0; col < seg.width; ++col) dst[col * H3 + r] = W[r * in_size + offset + col];
        seg.packed = packed_storage_.size();
      } else if (seg.invariant) {
        widest = std::max(widest, seg.width);
      }
      if (!seg.invariant && h.fused_cell) {
        // The cell kernel reads these columns transposed: [width][3H], unpacked.
        packed_storage_.resize(seg.packed + seg.width * H3);
        float* dst = packed_storage_.data() + seg.packed;
        for (size_t r = 0; r < H3; ++r)
          for (size_t col = 0; col < seg.width; ++col) dst[col * H3 + r] = W[r * in_size + offset + col];
      } else {
        columns.resize(H3 * seg.width);
        for (size_t r = 0; r < H3; ++r)
          for (size_t col = 0; col < seg.width; ++col) columns[r * seg.width + col] = W[r * in_size + offset + col];
        packed_storage_.resize(seg.packed + k_->packed_floats(H3, seg.width));
        k_->pack_linear(columns.data(), H3, seg.width, packed_storage_.data() + seg.packed);
      }
      offset += seg.width;
      h.segments.push_back(seg);
    }
    h.buffer = planner_.add_buffer(max_rows * H3 * sizeof(float), 0, static_cast<int>(nops) + 1);
    h.group_in = planner_.add_buffer(std::max<size_t>(widest, 1) * max_rows * sizeof(float), 0, static_cast<int>(nops) + 1);
    h.group_out = planner_.add_buffer(max_rows * H3 * sizeof(float), 0, static_cast<int>(nops) + 1);
    hoist_of_op_[plan.op] = static_cast<int>(hoists_.size());
    skip_op_[plan.concat] = 1;
    hoists_.push_back(std::move(h));
  }
  planner_.plan();
  arena_bytes_ = planner_.arena_bytes();
  carried_.assign(nops, {nullptr, nullptr});
  recurrent_override_.assign(nops, nullptr);
  key_mask_.assign(nops, nullptr);
  values_.assign(nv, nullptr);
  scratch_.assign(nops, nullptr);
  return Status::Ok();
}

void GraphExecutor::pack_matrix(size_t op_index, size_t param, size_t out, size_t in) {
  const size_t at = packed_storage_.size();
  packed_storage_.resize(at + k_->packed_floats(out, in));
  k_->pack_linear(graph_->ops[op_index].params[param]->data, out, in, packed_storage_.data() + at);
  packed_offset_[op_index][param] = at;
}

void GraphExecutor::bind(unsigned char* arena) {
  for (size_t v = 0; v < values_.size(); ++v)
    values_[v] = value_buffer_[v] < 0 ? nullptr
                                      : reinterpret_cast<float*>(arena + planner_.offset(value_buffer_[v]));
  for (size_t i = 0; i < scratch_.size(); ++i)
    scratch_[i] = scratch_buffer_[i] < 0 ? nullptr
                                         : reinterpret_cast<float*>(arena + planner_.offset(scratch_buffer_[i]));
  for (Hoist& h : hoists_) {
    h.data = reinterpret_cast<float*>(arena + planner_.offset(h.buffer));
    h.group_x = reinterpret_cast<float*>(arena + planner_.offset(h.group_in));
    h.group_sum = reinterpret_cast<float*>(arena + planner_.offset(h.group_out));
  }
  for (Fusion& f : fusions_) f.data = reinterpret_cast<float*>(arena + planner_.offset(f.buffer));
  planner_.poison_red_zones(arena);  // sanitizer builds: a write past a buffer is reported
}

void GraphExecutor::carry_lstm_state(size_t op_index, float* h, float* c) {
  carried_[op_index] = {h, c};  // sized by prepare(): no allocation here
}

void GraphExecutor::mask_attention_keys(size_t op_index, const unsigned char* present) {
  key_mask_[op_index] = present;
}

void GraphExecutor::begin_loop(size_t rows, const LoopRows& shared) {
  for (Hoist& h : hoists_) {
    const OpNode& op = graph_->ops[h.op];
    const size_t H3 = 3 * static_cast<size_t>(std::get<GruCellAttrs>(op.attrs).hidden_size);
    const float* b_ih = op.params[2]->data;
    if (!shared.group_begin || !shared.hot) {  // every row on its own
      bool first = true;
      for (const Segment& seg : h.segments) {
        if (!seg.invariant) continue;
        k_->linear_packed(value(seg.value), seg.width, rows, seg.width, packed_storage_.data() + seg.packed,
                          first ? b_ih : nullptr, H3, h.data, H3, !first);
        first = false;
      }
      continue;
    }
    // Per group (agent): b_ih + W·[the invariant inputs other than z], from each group's first row.
    const size_t G = shared.groups;
    bool first = true;
    for (const Segment& seg : h.segments) {
      if (!seg.invariant || seg.onehot) continue;
      for (size_t g = 0; g < G; ++g)
        std::memcpy(h.group_x + g * seg.width, value(seg.value) + shared.group_begin[g] * seg.width,
                    seg.width * sizeof(float));
      k_->linear_packed(h.group_x, seg.width, G, seg.width, packed_storage_.data() + seg.packed,
                        first ? b_ih : nullptr, H3, h.group_sum, H3, !first);
      first = false;
    }
    if (first)
      for (size_t g = 0; g < G; ++g) std::memcpy(h.group_sum + g * H3, b_ih, H3 * sizeof(float));
    // Per row: its group's sum plus the gathered W_z columns of its ones.
    for (size_t g = 0; g < G; ++g)
      for (size_t r = shared.group_begin[g]; r < shared.group_begin[g + 1]; ++r) {
        float* dst = h.data + r * H3;
        std::memcpy(dst, h.group_sum + g * H3, H3 * sizeof(float));
        for (const Segment& seg : h.segments) {
          if (!seg.onehot) continue;
          for (size_t i = 0; i < shared.hot_per_row; ++i) {
            const size_t hot = static_cast<size_t>(shared.hot[r * shared.hot_per_row + i]);
            const float* col = packed_storage_.data() + seg.columns + hot * H3;
            for (size_t j = 0; j < H3; ++j) dst[j] += col[j];
          }
        }
      }
  }
}

void GraphExecutor::run_ops(size_t rows, const int* first_history_index, size_t begin, size_t end) {
  for (size_t i = begin; i < std::min(end, graph_->ops.size()); ++i) {
    if (skip_op_[i]) continue;
    if (fusion_of_op_[i] >= 0) run_fusion(fusions_[static_cast<size_t>(fusion_of_op_[i])], rows);
    else run_op(graph_->ops[i], i, rows, first_history_index);
  }
}

void GraphExecutor::run_fusion(const Fusion& f, size_t rows) {
  const LinearFusion& plan = rewrites_.linear_fusions[f.plan];
  k_->linear_packed(value(plan.input), plan.in, rows, plan.in, packed_storage_.data() + f.packed,
                    packed_storage_.data() + f.bias, plan.out, f.data, plan.out, false);
  size_t col = 0;
  for (size_t i : plan.ops) {  // scatter the stacked columns to each op's output
    const int v = graph_->ops[i].outputs[0];
    const size_t o = size(v);
    float* dst = value(v);
    for (size_t r = 0; r < rows; ++r) std::memcpy(dst + r * o, f.data + r * plan.out + col, o * sizeof(float));
    col += o;
  }
}

void GraphExecutor::run_lstm(const OpNode& op, size_t op_index, const LstmAttrs& a, float* scratch, size_t rows,
                             const int* fhi) {
  const size_t H = static_cast<size_t>(a.hidden_size), in = static_cast<size_t>(a.input_size);
  const int x_id = op.inputs[0];
  const size_t T = size(x_id) / in;
  const float* x = value(x_id);
  float* gates = scratch;
  float* hf = gates + rows * 4 * H;
  float* cf = hf + rows * H;
  float* hb = cf + rows * H;
  float* cb = hb + rows * H;
  unsigned char* active = reinterpret_cast<unsigned char*>(cb + rows * H);

  auto start_of = [&](size_t r) { return a.start == LstmStart::FirstHistoryIndex && fhi ? fhi[r] : 0; };
  auto direction = [&](size_t param0, float* h, float* c, bool backward) {
    const float* W_ih = packed(op_index, param0);
    const float* W_hh = packed(op_index, param0 + 1);
    const TensorView* b_ih = op.params[param0 + 2];
    const TensorView* b_hh = op.params[param0 + 3];
    for (size_t step = 0; step < T; ++step) {
      const size_t t = backward ? T - 1 - step : step;
      for (size_t r = 0; r < rows; ++r) active[r] = static_cast<int>(t) >= start_of(r);
      k_->linear_packed(x + t * in, T * in, rows, in, W_ih, b_ih->data, 4 * H, gates, 4 * H, false);
      k_->linear_packed(h, H, rows, H, W_hh, b_hh->data, 4 * H, gates, 4 * H, true);
      k_->lstm_cell(gates, rows, H, active, h, c);
    }
  };

  float* carry_h = op_index < carried_.size() ? carried_[op_index].first : nullptr;
  float* carry_c = op_index < carried_.size() ? carried_[op_index].second : nullptr;
  if (carry_h && carry_c) {
    std::memcpy(hf, carry_h, rows * H * sizeof(float));
    std::memcpy(cf, carry_c, rows * H * sizeof(float));
  } else if (a.initial_state) {
    std::memcpy(hf, value(op.inputs[1]), rows * H * sizeof(float));
    std::memcpy(cf, value(op.inputs[2]), rows * H * sizeof(float));
  } else {
    std::fill(hf, hf + rows * H, 0.f);
    std::fill(cf, cf + rows * H, 0.f);
  }
  direction(0, hf, cf, false);
  if (carry_h && carry_c) {
    std::memcpy(carry_h, hf, rows * H * sizeof(float));
    std::memcpy(carry_c, cf, rows * H * sizeof(float));
  }
  float* out = value(op.outputs[0]);
  const size_t out_dim = size(op.outputs[0]);
  if (a.bidirectional) {
    std::fill(hb, hb + rows * H, 0.f);
    std::fill(cb, cb + rows * H, 0.f);
    direction(4, hb, cb, true);
  }
  for (size_t r = 0; r < rows; ++r) {
    float* o = out + r * out_dim;
    std::memcpy(o, hf + r * H, H * sizeof(float));
    size_t at = H;
    if (a.bidirectional) {
      std::memcpy(o + at, hb + r * H, H * sizeof(float));
      at += H;
    }
    if (a.output == LstmOutput::FinalStates) {
      std::memcpy(o + at, cf + r * H, H * sizeof(float));
      at += H;
      if (a.bidirectional) std::memcpy(o + at, cb + r * H, H * sizeof(float));
    }
  }
}

void GraphExecutor::concat(const OpNode& op, size_t rows, size_t outer) {
  // Each input is `outer` blocks of its width; output block t is the inputs' blocks t side by side.
  const size_t out_size = size(op.outputs[0]);
  const size_t width = out_size / outer;
  float* out = value(op.outputs[0]);
  for (size_t r = 0; r < rows; ++r) {
    size_t col = 0;
    for (int in_id : op.inputs) {
      const size_t w = size(in_id) / outer;
      const float* src = value(in_id) + r * size(in_id);
      float* dst = out + r * out_size;
      for (size_t t = 0; t < outer; ++t) std::memcpy(dst + t * width + col, src + t * w, w * sizeof(float));
      col += w;
    }
  }
}

void GraphExecutor::run_op(const OpNode& op, size_t op_index, size_t rows, const int* fhi) {
  float* scratch = scratch_[op_index];
  const int out_id = op.outputs[0];
  float* out = value(out_id);
  const size_t out_size = size(out_id);
  switch (op.kind) {
    case OpKind::Linear: {
      const auto& a = std::get<LinearAttrs>(op.attrs);
      const size_t in = static_cast<size_t>(a.in_features), o = static_cast<size_t>(a.out_features);
      const size_t vecs = size(op.inputs[0]) / in;  // a sequence value applies per time step
      k_->linear_packed(value(op.inputs[0]), in, rows * vecs, in, packed(op_index, 0),
                        a.bias ? op.params[1]->data : nullptr, o, out, o, false);
      break;
    }
    case OpKind::Concat:
      concat(op, rows, out_size / last_dim(graph_->values[static_cast<size_t>(out_id)].shape));
      break;
    case OpKind::Stack:  // [n, D] from n rows [D]: per batch row, the same bytes as a Concat of them
      concat(op, rows, 1);
      break;
    case OpKind::Relu:
      std::memcpy(out, value(op.inputs[0]), rows * out_size * sizeof(float));
      k_->relu(out, rows * out_size);
      break;
    case OpKind::LeakyRelu:
      std::memcpy(out, value(op.inputs[0]), rows * out_size * sizeof(float));
      k_->leaky_relu(out, rows * out_size, std::get<LeakyReluAttrs>(op.attrs).negative_slope);
      break;
    case OpKind::Tanh:
      std::memcpy(out, value(op.inputs[0]), rows * out_size * sizeof(float));
      k_->tanh(out, rows * out_size);
      break;
    case OpKind::Flatten:
      std::memcpy(out, value(op.inputs[0]), rows * out_size * sizeof(float));
      break;
    case OpKind::Scale: {
      const float* x = value(op.inputs[0]);
      const float* s = value(op.inputs[1]);
      const size_t ss = size(op.inputs[1]);
      for (size_t r = 0; r < rows; ++r)
        for (size_t j = 0; j < out_size; ++j) out[r * out_size + j] = x[r * out_size + j] * s[r * ss];
      break;
    }
    case OpKind::LSTM:
      run_lstm(op, op_index, std::get<LstmAttrs>(op.attrs), scratch, rows, fhi);
      break;
    case OpKind::GRUCell: {
      const auto& a = std::get<GruCellAttrs>(op.attrs);
      const size_t H = static_cast<size_t>(a.hidden_size), in = static_cast<size_t>(a.input_size);
      float* gi = scratch;
      // gh = W_hh h + b_hh, or the caller's step-0 table (override_recurrent).
      const float* gh = recurrent_override_[op_index];
      if (!gh) {
        float* buf = scratch + rows * 3 * H;
        k_->linear_packed(value(op.inputs[1]), H, rows, H, packed(op_index, 1), op.params[3]->data, 3 * H, buf,
                          3 * H, false);
        gh = buf;
      }
      std::memcpy(out, value(op.inputs[1]), rows * H * sizeof(float));
      const Hoist* hoist = hoist_of_op_[op_index] >= 0 ? &hoists_[static_cast<size_t>(hoist_of_op_[op_index])] : nullptr;
      if (hoist && hoist->fused_cell) {
        // W_ih*[invariant] + b_ih from begin_loop(); the action's columns go into the cell kernel.
        for (const Segment& seg : hoist->segments)
          if (!seg.invariant)
            k_->gru_cell_hoisted(hoist->data, value(seg.value), seg.width, packed_storage_.data() + seg.packed, gh,
                                 rows, H, out);
        break;
      }
      if (hoist) {
        // The invariant columns' product was computed by begin_loop(); add the rest.
        std::memcpy(gi, hoist->data, rows * 3 * H * sizeof(float));
        for (const Segment& seg : hoist->segments)
          if (!seg.invariant)
            k_->linear_packed(value(seg.value), seg.width, rows, seg.width, packed_storage_.data() + seg.packed,
                              nullptr, 3 * H, gi, 3 * H, true);
      } else {
        k_->linear_packed(value(op.inputs[0]), in, rows, in, packed(op_index, 0), op.params[2]->data, 3 * H, gi,
                          3 * H, false);
      }
      k_->gru_cell(gi, gh, rows, H, out);
      break;
    }
    case OpKind::AdditiveAttention: {
      // score_i = v . tanh(W1 key_i + W2 query); softmax over keys; weighted sum of keys.
      const auto& a = std::get<AttentionAttrs>(op.attrs);
      const size_t hid = static_cast<size_t>(a.hidden_size), ks = static_cast<size_t>(a.key_size);
      const size_t qs = static_cast<size_t>(a.query_size), nkeys = op.inputs.size() - 1;
      float* qproj = scratch;
      float* tmp = qproj + rows * hid;
      float* scores = tmp + rows * hid;
      k_->linear_packed(value(op.inputs[0]), qs, rows, qs, packed(op_index, 1), nullptr, hid, qproj, hid, false);
      const float* v = op.params[2]->data;
      for (size_t i = 0; i < nkeys; ++i) {
        std::memcpy(tmp, qproj, rows * hid * sizeof(float));
        k_->linear_packed(value(op.inputs[1 + i]), ks, rows, ks, packed(op_index, 0), nullptr, hid, tmp, hid, true);
        k_->tanh(tmp, rows * hid);
        for (size_t r = 0; r < rows; ++r) {
          float acc = 0.f;
          for (size_t j = 0; j < hid; ++j) acc += v[j] * tmp[r * hid + j];
          scores[r * nkeys + i] = acc;
        }
      }
      const unsigned char* present = op_index < key_mask_.size() ? key_mask_[op_index] : nullptr;
      for (size_t r = 0; r < rows; ++r) {
        float* s = scores + r * nkeys;
        float* o = out + r * ks;
        std::fill(o, o + ks, 0.f);
        if (present) {  // online: only the keys present in this row
          const unsigned char* pr = present + r * nkeys;
          float m = -INFINITY;
          for (size_t i = 0; i < nkeys; ++i)
            if (pr[i]) m = std::max(m, s[i]);
          if (m == -INFINITY) continue;  // no key: zero vector
          float total = 0.f;
          for (size_t i = 0; i < nkeys; ++i) total += (s[i] = pr[i] ? std::exp(s[i] - m) : 0.f);
          for (size_t i = 0; i < nkeys; ++i) {
            if (!pr[i]) continue;
            const float w = s[i] / total;
            const float* key = value(op.inputs[1 + i]) + r * ks;
            for (size_t j = 0; j < ks; ++j) o[j] += w * key[j];
          }
          continue;
        }
        const float m = *std::max_element(s, s + nkeys);
        float total = 0.f;
        for (size_t i = 0; i < nkeys; ++i) total += (s[i] = std::exp(s[i] - m));
        for (size_t i = 0; i < nkeys; ++i) {
          const float w = s[i] / total;
          const float* key = value(op.inputs[1 + i]) + r * ks;
          for (size_t j = 0; j < ks; ++j) o[j] += w * key[j];
        }
      }
      break;
    }
    case OpKind::Conv2d: {
      const auto& a = std::get<Conv2dAttrs>(op.attrs);
      const auto& in_shape = graph_->values[static_cast<size_t>(op.inputs[0])].shape;
      const size_t in_size = size(op.inputs[0]);
      for (size_t r = 0; r < rows; ++r)
        k_->conv2d(value(op.inputs[0]) + r * in_size, static_cast<size_t>(in_shape[0]),
                   static_cast<size_t>(in_shape[1]), static_cast<size_t>(in_shape[2]), op.params[0]->data,
                   op.params[1]->data, static_cast<size_t>(a.out_channels), static_cast<size_t>(a.kernel[0]),
                   static_cast<size_t>(a.kernel[1]), static_cast<size_t>(a.stride[0]),
                   static_cast<size_t>(a.stride[1]), out + r * out_size);
      break;
    }
    default:
      break;  // refused in prepare()
  }
}

}  // namespace trajrt
