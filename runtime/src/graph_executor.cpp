#include "graph_executor.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "trajrt/dcheck.h"

namespace trajrt {
namespace {

size_t product(const std::vector<int>& shape) {
  size_t n = 1;
  for (int d : shape) n *= static_cast<size_t>(std::max(d, 0));
  return n;
}

const char* kind_name(OpKind k) { return fb::EnumNameOpKind(k); }

constexpr size_t kNotPacked = static_cast<size_t>(-1);  // packed_offset_ of a param no kernel multiplies by

}  // namespace

Status GraphExecutor::prepare(const GraphDef& graph, size_t max_rows, const kernels::KernelTable& kernels,
                              const std::vector<int>& loop_invariant, bool rewrite, Precision precision) {
  graph_ = &graph;
  k_ = &kernels;
  // The fallback to fp32 is the caller's (choose_precision, once per predictor).
  TRAJRT_DCHECK(precision == Precision::fp32 || kernels.linear_packed_bf16);
  precision_ = precision;
  max_rows_ = max_rows;
  rewrites_ = rewrite ? plan_rewrites(graph, loop_invariant) : GraphRewrites{};
  planner_ = ArenaPlanner(64);
  weights_ = std::make_shared<PackedWeights>();
  plan_values();
  TRAJRT_RETURN_IF_ERROR(plan_ops());
  plan_fusions();
  plan_hoists();
  planner_.plan();
  arena_bytes_ = planner_.arena_bytes();
  values_.assign(graph.values.size(), nullptr);
  return Status::Ok();
}

// Value sizes and lifetimes (in op steps), one planner buffer per value.
void GraphExecutor::plan_values() {
  const GraphDef& graph = *graph_;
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
  // A skipped unread head is never written: its output lives from the start, so that no
  // buffer written before it shares its bytes, and it keeps the arena's zeros (log 1).
  for (size_t i : rewrites_.unread_heads)
    for (int v : graph.ops[i].outputs) first[static_cast<size_t>(v)] = -1;

  value_buffer_.assign(nv, -1);
  for (size_t v = 0; v < nv; ++v) {
    if (first[v] == -2) continue;                                       // never produced nor an input: unused
    const int lo = first[v] + 1, hi = std::max(last[v], first[v]) + 1;  // shift so inputs start at 0
    value_buffer_[v] = planner_.add_buffer(sizes_[v] * max_rows_ * sizeof(float), lo, hi);
  }
}

// Each op's registration, scratch and packed weights (its op file's prepare), and its
// operand table (pointers bound by bind()).
Status GraphExecutor::plan_ops() {
  const GraphDef& graph = *graph_;
  const size_t nops = graph.ops.size();
  regs_.assign(nops, nullptr);
  runs_.assign(nops, OpRun{});
  scratch_buffer_.assign(nops, -1);
  packed_offset_.assign(nops, {});
  packed_bf16_offset_.assign(nops, {});
  for (size_t i = 0; i < nops; ++i) {
    const OpNode& op = graph.ops[i];
    const OpRegistration* reg = op_registration(op.kind);
    if (!reg || !reg->run)
      return Status::Unsupported("graph '" + graph.name + "': op '" + op.name + "' of kind " + kind_name(op.kind) +
                                 " is not implemented by this runtime");
    OpPlan plan;
    TRAJRT_RETURN_IF_ERROR(reg->prepare(op, plan));
    regs_[i] = reg;
    if (plan.scratch_floats_per_row)
      scratch_buffer_[i] = planner_.add_buffer(plan.scratch_floats_per_row * max_rows_ * sizeof(float),
                                               static_cast<int>(i) + 1, static_cast<int>(i) + 1);
    packed_offset_[i].assign(op.params.size(), kNotPacked);
    for (size_t param : plan.packed_params) {
      const TensorView* t = op.params[param];
      pack_matrix(i, param, static_cast<size_t>(t->shape[0]), t->size / static_cast<size_t>(t->shape[0]));
    }
    packed_bf16_offset_[i].assign(op.params.size(), kNotPacked);
    if (precision_ == Precision::bf16)
      for (size_t param : plan.bf16_params) pack_matrix_bf16(i, param);
    OpRun& r = runs_[i];
    r.op = &op;
    r.k = k_;
    for (int v : op.inputs) {
      r.in_size.push_back(size(v));
      r.in_shape.push_back(&graph.values[static_cast<size_t>(v)].shape);
    }
    r.in.assign(op.inputs.size(), nullptr);
    r.out_size = size(op.outputs[0]);
    r.out_shape = &graph.values[static_cast<size_t>(op.outputs[0])].shape;
    r.packed.assign(op.params.size(), nullptr);
    r.packed_bf16.assign(op.params.size(), nullptr);
  }
  return Status::Ok();
}

// Rewrites planned by plan_rewrites() (graph_rewrites.h): unread heads skipped, fused sibling Linears...
void GraphExecutor::plan_fusions() {
  const GraphDef& graph = *graph_;
  const size_t nops = graph.ops.size();
  fusions_.clear();
  fusion_of_op_.assign(nops, -1);
  skip_op_.assign(nops, 0);
  for (size_t i : rewrites_.unread_heads) skip_op_[i] = 1;  // its output stays 0 (plan_values): log 1
  for (size_t fi = 0; fi < rewrites_.linear_fusions.size(); ++fi) {
    const LinearFusion& f = rewrites_.linear_fusions[fi];
    Fusion fu{fi, weights_->fp32.size(), 0, -1};
    std::vector<float> stacked, bias(f.out, 0.f);
    size_t row = 0;
    for (size_t i : f.ops) {
      const OpNode& op = graph.ops[i];
      const TensorView* W = op.params[0];
      stacked.insert(stacked.end(), W->data, W->data + W->size);
      const size_t o = static_cast<size_t>(std::get<LinearAttrs>(op.attrs).out_features);
      if (std::get<LinearAttrs>(op.attrs).bias)
        std::copy(op.params[1]->data, op.params[1]->data + o, bias.begin() + static_cast<long>(row));
      row += o;
      if (i != f.ops[0]) skip_op_[i] = 1;
    }
    weights_->fp32.resize(fu.packed + k_->packed_floats(f.out, f.in));
    k_->pack_linear(stacked.data(), f.out, f.in, weights_->fp32.data() + fu.packed);
    fu.bias = weights_->fp32.size();
    weights_->fp32.insert(weights_->fp32.end(), bias.begin(), bias.end());
    const int at = static_cast<int>(f.ops[0]) + 1;
    fu.buffer = planner_.add_buffer(max_rows_ * f.out * sizeof(float), at, at);
    fusion_of_op_[f.ops[0]] = static_cast<int>(fusions_.size());
    fusions_.push_back(fu);
  }
}

// W_ih's columns of one Concat segment of a hoisted GRUCell input, in the layout its use needs.
void GraphExecutor::pack_hoist_segment(const OpNode& op, Segment& seg, size_t offset, bool fused_cell) {
  const auto& a = std::get<GruCellAttrs>(op.attrs);
  const size_t H3 = 3 * static_cast<size_t>(a.hidden_size), in_size = static_cast<size_t>(a.input_size);
  const float* W = op.params[0]->data;
  auto transposed = [&](size_t at) {  // [width][3H], unpacked
    weights_->fp32.resize(at + seg.width * H3);
    float* dst = weights_->fp32.data() + at;
    for (size_t r = 0; r < H3; ++r)
      for (size_t col = 0; col < seg.width; ++col) dst[col * H3 + r] = W[r * in_size + offset + col];
  };
  if (seg.onehot) {
    // For the row gather: the columns transposed.
    seg.columns = weights_->fp32.size();
    transposed(seg.columns);
    seg.packed = weights_->fp32.size();
  }
  if (!seg.invariant && fused_cell) {
    transposed(seg.packed);  // the cell kernel reads these columns transposed
    return;
  }
  std::vector<float> columns(H3 * seg.width);
  for (size_t r = 0; r < H3; ++r)
    for (size_t col = 0; col < seg.width; ++col) columns[r * seg.width + col] = W[r * in_size + offset + col];
  weights_->fp32.resize(seg.packed + k_->packed_floats(H3, seg.width));
  k_->pack_linear(columns.data(), H3, seg.width, weights_->fp32.data() + seg.packed);
}

// ... and the loop-invariant part of GRUCell inputs hoisted (see the header).
void GraphExecutor::plan_hoists() {
  const GraphDef& graph = *graph_;
  const size_t nops = graph.ops.size();
  hoists_.clear();
  hoist_of_op_.assign(nops, -1);
  for (const GruInputHoist& plan : rewrites_.gru_hoists) {
    const OpNode& op = graph.ops[plan.op];
    const auto& a = std::get<GruCellAttrs>(op.attrs);
    const size_t H3 = 3 * static_cast<size_t>(a.hidden_size);
    Hoist h;
    h.op = plan.op;
    h.fused_cell = plan.fused_cell && static_cast<size_t>(a.hidden_size) <= kernels::kMaxHoistedGruHidden;
    size_t offset = 0, widest = 0;
    for (size_t si = 0; si < plan.segments.size(); ++si) {
      const int v = plan.segments[si];
      Segment seg{v, sizes_[static_cast<size_t>(v)], plan.invariant[si], weights_->fp32.size()};
      seg.onehot = plan.onehot[si];
      if (seg.invariant && !seg.onehot) widest = std::max(widest, seg.width);
      pack_hoist_segment(op, seg, offset, h.fused_cell);
      offset += seg.width;
      h.segments.push_back(seg);
      if (!seg.invariant) h.view.varying.push_back({nullptr, seg.width, nullptr});
    }
    h.view.fused_cell = h.fused_cell;
    h.buffer = planner_.add_buffer(max_rows_ * H3 * sizeof(float), 0, static_cast<int>(nops) + 1);
    h.group_in =
        planner_.add_buffer(std::max<size_t>(widest, 1) * max_rows_ * sizeof(float), 0, static_cast<int>(nops) + 1);
    h.group_out = planner_.add_buffer(max_rows_ * H3 * sizeof(float), 0, static_cast<int>(nops) + 1);
    hoist_of_op_[plan.op] = static_cast<int>(hoists_.size());
    skip_op_[plan.concat] = 1;
    hoists_.push_back(std::move(h));
  }
  for (Hoist& h : hoists_) runs_[h.op].state.hoist = &h.view;
}

void GraphExecutor::pack_matrix(size_t op_index, size_t param, size_t out, size_t in) {
  const size_t at = weights_->fp32.size();
  weights_->fp32.resize(at + k_->packed_floats(out, in));
  k_->pack_linear(graph_->ops[op_index].params[param]->data, out, in, weights_->fp32.data() + at);
  packed_offset_[op_index][param] = at;
}

// A bf16 packing of param `param`; none (the op stays fp32) past the kernel's reduction limit.
void GraphExecutor::pack_matrix_bf16(size_t op_index, size_t param) {
  const TensorView* t = graph_->ops[op_index].params[param];
  const size_t out = static_cast<size_t>(t->shape[0]), in = t->size / out;
  if (in > kernels::kMaxBf16Inner) return;
  const size_t at = weights_->bf16.size();
  weights_->bf16.resize(at + k_->packed_bf16_words(out, in));
  k_->pack_linear_bf16(t->data, out, in, weights_->bf16.data() + at);
  packed_bf16_offset_[op_index][param] = at;
}

void GraphExecutor::share_weights_of(const GraphExecutor& other) {
  if (other.graph_ == graph_ && other.k_ == k_ && other.precision_ == precision_ && other.weights_ &&
      other.weights_->fp32 == weights_->fp32 && other.weights_->bf16 == weights_->bf16)
    weights_ = other.weights_;
}

void GraphExecutor::bind(unsigned char* arena) {
  for (size_t v = 0; v < values_.size(); ++v)
    values_[v] = value_buffer_[v] < 0 ? nullptr : reinterpret_cast<float*>(arena + planner_.offset(value_buffer_[v]));
  for (Hoist& h : hoists_) {
    h.data = reinterpret_cast<float*>(arena + planner_.offset(h.buffer));
    h.group_x = reinterpret_cast<float*>(arena + planner_.offset(h.group_in));
    h.group_sum = reinterpret_cast<float*>(arena + planner_.offset(h.group_out));
    h.view.base = h.data;
  }
  for (Fusion& f : fusions_) f.data = reinterpret_cast<float*>(arena + planner_.offset(f.buffer));
  bind_ops(arena);
  planner_.poison_red_zones(arena);  // sanitizer builds: a write past a buffer is reported
}

// The pointers that follow the values' buffers: each op's inputs and output, and the
// hoisted GRU inputs' varying parts.
void GraphExecutor::bind_value_operands() {
  for (OpRun& r : runs_) {
    for (size_t j = 0; j < r.op->inputs.size(); ++j) r.in[j] = value(r.op->inputs[j]);
    r.out = value(r.op->outputs[0]);
  }
  for (Hoist& h : hoists_) {
    size_t part = 0;
    for (const Segment& seg : h.segments)
      if (!seg.invariant) h.view.varying[part++] = {value(seg.value), seg.width, weights_->fp32.data() + seg.packed};
  }
}

void GraphExecutor::swap_values(int a, int b) {
  auto whole_run = [&](int v) {  // graph inputs and outputs own their buffers for the whole run
    const auto& in = graph_->inputs;
    const auto& out = graph_->outputs;
    return std::find(in.begin(), in.end(), v) != in.end() || std::find(out.begin(), out.end(), v) != out.end();
  };
  TRAJRT_DCHECK(a != b && size(a) == size(b) && whole_run(a) && whole_run(b));
  (void)whole_run;
  std::swap(values_[static_cast<size_t>(a)], values_[static_cast<size_t>(b)]);
  bind_value_operands();
}

// Every op's operand pointers: its values, its scratch, its packed weights.
void GraphExecutor::bind_ops(unsigned char* arena) {
  bind_value_operands();
  for (size_t i = 0; i < runs_.size(); ++i) {
    OpRun& r = runs_[i];
    const OpNode& op = *r.op;
    r.scratch =
        scratch_buffer_[i] < 0 ? nullptr : reinterpret_cast<float*>(arena + planner_.offset(scratch_buffer_[i]));
    for (size_t p = 0; p < op.params.size(); ++p) {
      r.packed[p] = packed_offset_[i][p] == kNotPacked ? nullptr : weights_->fp32.data() + packed_offset_[i][p];
      r.packed_bf16[p] =
          packed_bf16_offset_[i][p] == kNotPacked ? nullptr : weights_->bf16.data() + packed_bf16_offset_[i][p];
    }
  }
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
        k_->linear_packed(value(seg.value), seg.width, rows, seg.width, weights_->fp32.data() + seg.packed,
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
      k_->linear_packed(h.group_x, seg.width, G, seg.width, weights_->fp32.data() + seg.packed, first ? b_ih : nullptr,
                        H3, h.group_sum, H3, !first);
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
            const float* col = weights_->fp32.data() + seg.columns + hot * H3;
            for (size_t j = 0; j < H3; ++j) dst[j] += col[j];
          }
        }
      }
  }
}

void GraphExecutor::run_ops(size_t rows, const int* first_history_index, size_t begin, size_t end) {
  for (size_t i = begin; i < std::min(end, runs_.size()); ++i) {
    if (skip_op_[i]) continue;
    if (fusion_of_op_[i] >= 0)
      run_fusion(fusions_[static_cast<size_t>(fusion_of_op_[i])], rows);
    else
      regs_[i]->run(runs_[i], rows, first_history_index);
  }
}

void GraphExecutor::run_fusion(const Fusion& f, size_t rows) {
  const LinearFusion& plan = rewrites_.linear_fusions[f.plan];
  k_->linear_packed(value(plan.input), plan.in, rows, plan.in, weights_->fp32.data() + f.packed,
                    weights_->fp32.data() + f.bias, plan.out, f.data, plan.out, false);
  size_t col = 0;
  for (size_t i : plan.ops) {  // scatter the stacked columns to each op's output
    const int v = graph_->ops[i].outputs[0];
    const size_t o = size(v);
    float* dst = value(v);
    // A loop, not a memcpy per row: the heads' outputs are 1-2 floats, a library call each.
    for (size_t r = 0; r < rows; ++r)
      for (size_t c = 0; c < o; ++c) dst[r * o + c] = f.data[r * plan.out + col + c];
    col += o;
  }
}

}  // namespace trajrt
