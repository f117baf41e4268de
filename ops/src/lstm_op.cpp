// LSTM: a sequence encoder over x [T, input_size], one or two directions, params per
// direction [W_ih (4H, in), W_hh (4H, H), b_ih (4H), b_hh (4H)] (PyTorch gate order i, f,
// g, o). Output [dirs * H] (LastHidden) or [dirs * 2H] (FinalStates: h's then c's).
// With start FirstHistoryIndex row r reads rows first_history_index[r]..T-1 only.
// Op state: carry_h/carry_c (the online encoder) start the forward direction from the
// given state and receive its final state.
#include <algorithm>
#include <cstring>

#include "op_registrations.h"

namespace trajrt {
namespace {

Status check_params(const OpCheck& c, const fb::LstmAttrs& a, size_t dirs) {
  const int in_size = a.input_size(), h = a.hidden_size();
  TRAJRT_RETURN_IF_ERROR(c.expect_params(4 * dirs));
  for (size_t d = 0; d < dirs; ++d) {
    TRAJRT_RETURN_IF_ERROR(c.expect_param_shape(4 * d + 0, "W_ih", {4 * h, in_size}));
    TRAJRT_RETURN_IF_ERROR(c.expect_param_shape(4 * d + 1, "W_hh", {4 * h, h}));
    TRAJRT_RETURN_IF_ERROR(c.expect_param_shape(4 * d + 2, "b_ih", {4 * h}));
    TRAJRT_RETURN_IF_ERROR(c.expect_param_shape(4 * d + 3, "b_hh", {4 * h}));
  }
  return Status::Ok();
}

Status check(const OpCheck& c) {
  const fb::LstmAttrs* a = c.op().attrs_as_LstmAttrs();
  if (!a) return c.attrs_missing("LstmAttrs");
  const int in_size = a->input_size(), h = a->hidden_size();
  if (!size_ok(in_size) || !size_ok(h)) return c.error(cat("has input/hidden size outside [1, ", kMaxAttrSize, "]"));
  if (a->start() > fb::LstmStart::MAX || a->output() > fb::LstmOutput::MAX)
    return c.unsupported("has an unknown start/output mode");
  const size_t dirs = a->bidirectional() ? 2 : 1;
  const size_t n_in = a->initial_state() ? 3 : 1;
  TRAJRT_RETURN_IF_ERROR(c.expect_io(n_in, n_in, 1));
  TRAJRT_RETURN_IF_ERROR(check_params(c, *a, dirs));
  const Shape& x = c.in(0);
  if (x.size() != 2 || x[0] < 1 || x[1] != in_size)
    return c.error(cat(c.in_desc(0), " is not a [T, ", in_size, "] sequence with T >= 1"));
  for (size_t i = 1; i < n_in; ++i) {
    if (numel(c.in(i)) != h)
      return c.error(cat("initial state ", c.in_desc(i), " does not have hidden_size ", h, " elements"));
  }
  const int expected = static_cast<int>(dirs) * h * (a->output() == fb::LstmOutput::FinalStates ? 2 : 1);
  if (c.out(0) != Shape{expected})
    return c.error(cat(c.out_desc(), " does not match [", expected, "] (", dirs, " direction(s), ",
                       fb::EnumNameLstmOutput(a->output()), ")"));
  return Status::Ok();
}

Status prepare(const OpNode& op, OpPlan& plan) {
  const auto& a = std::get<LstmAttrs>(op.attrs);
  const size_t H = static_cast<size_t>(a.hidden_size);
  plan.scratch_floats_per_row = 4 * H + 4 * H + 1;  // gates, h and c of both directions, active flags
  for (size_t d = 0; d < op.params.size(); d += 4) plan.packed_params.insert(plan.packed_params.end(), {d, d + 1});
  return Status::Ok();
}

// The buffers of one run, carved from the op's scratch.
struct LstmScratch {
  float* gates;
  float* hf;
  float* cf;
  float* hb;
  float* cb;
  unsigned char* active;
};

LstmScratch carve(float* scratch, size_t rows, size_t H) {
  LstmScratch s;
  s.gates = scratch;
  s.hf = s.gates + rows * 4 * H;
  s.cf = s.hf + rows * H;
  s.hb = s.cf + rows * H;
  s.cb = s.hb + rows * H;
  s.active = reinterpret_cast<unsigned char*>(s.cb + rows * H);
  return s;
}

// One direction over the sequence, from (h, c) as given; param0 is its first param.
void run_direction(const OpRun& r, size_t param0, size_t rows, const int* fhi, bool backward, const LstmScratch& s,
                   float* h, float* c) {
  const auto& a = std::get<LstmAttrs>(r.op->attrs);
  const size_t H = static_cast<size_t>(a.hidden_size), in = static_cast<size_t>(a.input_size);
  const size_t T = r.in_size[0] / in;
  const bool from_fhi = a.start == LstmStart::FirstHistoryIndex && fhi;
  for (size_t step = 0; step < T; ++step) {
    const size_t t = backward ? T - 1 - step : step;
    for (size_t row = 0; row < rows; ++row) s.active[row] = static_cast<int>(t) >= (from_fhi ? fhi[row] : 0);
    r.k->linear_packed(r.in[0] + t * in, T * in, rows, in, r.packed[param0], r.op->params[param0 + 2]->data, 4 * H,
                       s.gates, 4 * H, false);
    r.k->linear_packed(h, H, rows, H, r.packed[param0 + 1], r.op->params[param0 + 3]->data, 4 * H, s.gates, 4 * H,
                       true);
    r.k->lstm_cell(s.gates, rows, H, s.active, h, c);
  }
}

// out row = [h_fwd, h_bwd?, c_fwd?, c_bwd?] as the attrs say.
void write_output(const OpRun& r, size_t rows, const LstmScratch& s) {
  const auto& a = std::get<LstmAttrs>(r.op->attrs);
  const size_t H = static_cast<size_t>(a.hidden_size);
  for (size_t row = 0; row < rows; ++row) {
    float* o = r.out + row * r.out_size;
    std::memcpy(o, s.hf + row * H, H * sizeof(float));
    size_t at = H;
    if (a.bidirectional) {
      std::memcpy(o + at, s.hb + row * H, H * sizeof(float));
      at += H;
    }
    if (a.output == LstmOutput::FinalStates) {
      std::memcpy(o + at, s.cf + row * H, H * sizeof(float));
      at += H;
      if (a.bidirectional) std::memcpy(o + at, s.cb + row * H, H * sizeof(float));
    }
  }
}

void run(const OpRun& r, size_t rows, const int* fhi) {
  const auto& a = std::get<LstmAttrs>(r.op->attrs);
  const size_t H = static_cast<size_t>(a.hidden_size);
  const LstmScratch s = carve(r.scratch, rows, H);
  const bool carried = r.state.carry_h && r.state.carry_c;
  if (carried) {
    std::memcpy(s.hf, r.state.carry_h, rows * H * sizeof(float));
    std::memcpy(s.cf, r.state.carry_c, rows * H * sizeof(float));
  } else if (a.initial_state) {
    std::memcpy(s.hf, r.in[1], rows * H * sizeof(float));
    std::memcpy(s.cf, r.in[2], rows * H * sizeof(float));
  } else {
    std::fill(s.hf, s.hf + rows * H, 0.f);
    std::fill(s.cf, s.cf + rows * H, 0.f);
  }
  run_direction(r, 0, rows, fhi, false, s, s.hf, s.cf);
  if (carried) {
    std::memcpy(r.state.carry_h, s.hf, rows * H * sizeof(float));
    std::memcpy(r.state.carry_c, s.cf, rows * H * sizeof(float));
  }
  if (a.bidirectional) {
    std::fill(s.hb, s.hb + rows * H, 0.f);
    std::fill(s.cb, s.cb + rows * H, 0.f);
    run_direction(r, 4, rows, fhi, true, s, s.hb, s.cb);
  }
  write_output(r, rows, s);
}

// Per step and direction: 4 gates of H outputs, each a product with [x, h].
uint64_t flops(const OpNode& op, const OpSize& size) {
  const auto& a = std::get<LstmAttrs>(op.attrs);
  const uint64_t steps = std::max<uint64_t>(1, size.in / static_cast<uint64_t>(std::max(1, a.input_size)));
  const uint64_t gates = flops_mul(flops_mul(8, flops_factor(a.hidden_size)),
                                   flops_add(flops_factor(a.input_size), flops_factor(a.hidden_size)));
  return flops_mul(flops_mul(gates, steps), a.bidirectional ? 2 : 1);
}

}  // namespace

const OpRegistration& register_lstm() {
  static const OpRegistration reg{OpKind::LSTM, check, prepare, run, flops};
  return reg;
}

}  // namespace trajrt
