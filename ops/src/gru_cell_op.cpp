// GRUCell: h' = GRU(x, h) (PyTorch gate order r, z, n); inputs [x (in), h (H)], output
// [H]; params [W_ih (3H, in), W_hh (3H, H), b_ih (3H), b_hh (3H)].
// Op state: `recurrent` replaces W_hh h + b_hh by the caller's table (the decoder's step
// 0); `hoist` gives W_ih x in parts (GraphExecutor's loop-invariant hoist), either added
// here to the varying parts' product or, with fused_cell, by the cell kernel itself.
// Precision: W_hh h may run in bf16 (bf16_params; the opt-in bf16 decoder, precision.h),
// the rest of the cell stays fp32.
#include <cstring>

#include "op_registrations.h"

namespace trajrt {
namespace {

Status check(const OpCheck& c) {
  const fb::GruCellAttrs* a = c.op().attrs_as_GruCellAttrs();
  if (!a) return c.attrs_missing("GruCellAttrs");
  const int in_size = a->input_size(), h = a->hidden_size();
  if (!size_ok(in_size) || !size_ok(h)) return c.error(cat("has input/hidden size outside [1, ", kMaxAttrSize, "]"));
  TRAJRT_RETURN_IF_ERROR(c.expect_io(2, 2, 1));
  TRAJRT_RETURN_IF_ERROR(c.expect_params(4));
  TRAJRT_RETURN_IF_ERROR(c.expect_param_shape(0, "W_ih", {3 * h, in_size}));
  TRAJRT_RETURN_IF_ERROR(c.expect_param_shape(1, "W_hh", {3 * h, h}));
  TRAJRT_RETURN_IF_ERROR(c.expect_param_shape(2, "b_ih", {3 * h}));
  TRAJRT_RETURN_IF_ERROR(c.expect_param_shape(3, "b_hh", {3 * h}));
  TRAJRT_RETURN_IF_ERROR(c.expect_in_shape(0, "x", {in_size}));
  TRAJRT_RETURN_IF_ERROR(c.expect_in_shape(1, "hidden", {h}));
  return c.expect_out_shape({h});
}

Status prepare(const OpNode& op, OpPlan& plan) {
  plan.scratch_floats_per_row = 6 * static_cast<size_t>(std::get<GruCellAttrs>(op.attrs).hidden_size);  // gi, gh
  plan.packed_params = {0, 1};
  plan.bf16_params = {1};
  return Status::Ok();
}

// gh = W_hh h + b_hh into `gh`, in bf16 when the executor packed W_hh so.
void recurrent_gates(const OpRun& r, size_t rows, size_t H, float* gh) {
  if (const uint16_t* w = packed_bf16_of(r, 1))
    r.k->linear_packed_bf16(r.in[1], H, rows, H, w, r.op->params[3]->data, 3 * H, gh, 3 * H, false);
  else
    r.k->linear_packed(r.in[1], H, rows, H, r.packed[1], r.op->params[3]->data, 3 * H, gh, 3 * H, false);
}

// gi = W_ih x + b_ih into `gi`, from the hoisted parts when there are.
void input_gates(const OpRun& r, size_t rows, size_t H, float* gi) {
  if (const GruHoistedInput* hoist = r.state.hoist) {
    // The invariant columns' product was computed before the loop; add the rest.
    std::memcpy(gi, hoist->base, rows * 3 * H * sizeof(float));
    for (const GruHoistedInput::Part& p : hoist->varying)
      r.k->linear_packed(p.x, p.width, rows, p.width, p.packed, nullptr, 3 * H, gi, 3 * H, true);
    return;
  }
  const size_t in = static_cast<size_t>(std::get<GruCellAttrs>(r.op->attrs).input_size);
  r.k->linear_packed(r.in[0], in, rows, in, r.packed[0], r.op->params[2]->data, 3 * H, gi, 3 * H, false);
}

void run(const OpRun& r, size_t rows, const int*) {
  const size_t H = static_cast<size_t>(std::get<GruCellAttrs>(r.op->attrs).hidden_size);
  float* gi = r.scratch;
  const float* gh = r.state.recurrent;
  if (!gh) {
    float* buf = r.scratch + rows * 3 * H;
    recurrent_gates(r, rows, H, buf);
    gh = buf;
  }
  const GruHoistedInput* hoist = r.state.hoist;
  if (hoist && hoist->fused_cell) {  // one varying part (GraphExecutor fuses only then)
    const GruHoistedInput::Part& p = hoist->varying[0];
    r.k->gru_cell_hoisted(hoist->base, p.x, p.width, p.packed, gh, rows, H, r.in[1], r.out);
    return;
  }
  std::memcpy(r.out, r.in[1], rows * H * sizeof(float));  // gru_cell updates h in place
  input_gates(r, rows, H, gi);
  r.k->gru_cell(gi, gh, rows, H, r.out);
}

// 3 gates of H outputs, each a product with x and with h.
uint64_t flops(const OpNode& op, const OpSize&) {
  const auto& a = std::get<GruCellAttrs>(op.attrs);
  return flops_mul(flops_mul(6, flops_factor(a.hidden_size)),
                   flops_add(flops_factor(a.input_size), flops_factor(a.hidden_size)));
}

}  // namespace

const OpRegistration& register_gru_cell() {
  static const OpRegistration reg{OpKind::GRUCell, check, prepare, run, flops};
  return reg;
}

}  // namespace trajrt
