// AdditiveAttention: inputs [query (query_size), key_0 .. key_n-1 (key_size each)],
// params [W1 (hidden, key_size), W2 (hidden, query_size), v (1, hidden)], output
// [key_size]: score_i = v . tanh(W1 key_i + W2 query), softmax over the keys, the
// weighted sum of the keys.
// Op state: key_mask (the online encoder) restricts row r to the keys i with
// key_mask[r * n + i] != 0; a row with no key gets a zero vector.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "op_registrations.h"

namespace trajrt {
namespace {

Status check(const OpCheck& c) {
  const fb::AttentionAttrs* a = c.op().attrs_as_AttentionAttrs();
  if (!a) return c.attrs_missing("AttentionAttrs");
  if (!size_ok(a->key_size()) || !size_ok(a->query_size()) || !size_ok(a->hidden_size()))
    return c.error(cat("has sizes outside [1, ", kMaxAttrSize, "]"));
  TRAJRT_RETURN_IF_ERROR(c.expect_io(2, OpCheck::kAnyCount, 1));
  TRAJRT_RETURN_IF_ERROR(c.expect_params(3));
  TRAJRT_RETURN_IF_ERROR(c.expect_param_shape(0, "W1", {a->hidden_size(), a->key_size()}));
  TRAJRT_RETURN_IF_ERROR(c.expect_param_shape(1, "W2", {a->hidden_size(), a->query_size()}));
  TRAJRT_RETURN_IF_ERROR(c.expect_param_shape(2, "v", {1, a->hidden_size()}));
  TRAJRT_RETURN_IF_ERROR(c.expect_in_shape(0, "query", {a->query_size()}));
  for (size_t i = 1; i < c.inputs(); ++i) TRAJRT_RETURN_IF_ERROR(c.expect_in_shape(i, "key", {a->key_size()}));
  return c.expect_out_shape({a->key_size()});
}

Status prepare(const OpNode& op, OpPlan& plan) {
  // query projection, one key's projection, one score per key
  plan.scratch_floats_per_row =
      2 * static_cast<size_t>(std::get<AttentionAttrs>(op.attrs).hidden_size) + op.inputs.size();
  plan.packed_params = {0, 1};
  return Status::Ok();
}

// scores[r * nkeys + i] = v . tanh(W1 key_i + W2 query) for every row and key.
void score_keys(const OpRun& r, size_t rows, float* scores) {
  const auto& a = std::get<AttentionAttrs>(r.op->attrs);
  const size_t hid = static_cast<size_t>(a.hidden_size), ks = static_cast<size_t>(a.key_size);
  const size_t qs = static_cast<size_t>(a.query_size), nkeys = r.in.size() - 1;
  float* qproj = r.scratch;
  float* tmp = qproj + rows * hid;
  r.k->linear_packed(r.in[0], qs, rows, qs, r.packed[1], nullptr, hid, qproj, hid, false);
  const float* v = r.op->params[2]->data;
  for (size_t i = 0; i < nkeys; ++i) {
    std::memcpy(tmp, qproj, rows * hid * sizeof(float));
    r.k->linear_packed(r.in[1 + i], ks, rows, ks, r.packed[0], nullptr, hid, tmp, hid, true);
    r.k->tanh(tmp, rows * hid);
    for (size_t row = 0; row < rows; ++row) {
      float acc = 0.f;
      for (size_t j = 0; j < hid; ++j) acc += v[j] * tmp[row * hid + j];
      scores[row * nkeys + i] = acc;
    }
  }
}

// o = sum_i softmax(s)_i key_i over the keys present (all when present is null).
void attend(const OpRun& r, size_t row, float* s, const unsigned char* present, float* o) {
  const size_t ks = r.out_size, nkeys = r.in.size() - 1;
  std::fill(o, o + ks, 0.f);
  float m = -INFINITY;
  for (size_t i = 0; i < nkeys; ++i)
    if (!present || present[i]) m = std::max(m, s[i]);
  if (m == -INFINITY) return;  // no key: zero vector
  float total = 0.f;
  for (size_t i = 0; i < nkeys; ++i) total += (s[i] = !present || present[i] ? std::exp(s[i] - m) : 0.f);
  for (size_t i = 0; i < nkeys; ++i) {
    if (present && !present[i]) continue;
    const float w = s[i] / total;
    const float* key = r.in[1 + i] + row * ks;
    for (size_t j = 0; j < ks; ++j) o[j] += w * key[j];
  }
}

void run(const OpRun& r, size_t rows, const int*) {
  const size_t hid = static_cast<size_t>(std::get<AttentionAttrs>(r.op->attrs).hidden_size);
  const size_t nkeys = r.in.size() - 1;
  float* scores = r.scratch + 2 * rows * hid;
  score_keys(r, rows, scores);
  for (size_t row = 0; row < rows; ++row) {
    const unsigned char* present = r.state.key_mask ? r.state.key_mask + row * nkeys : nullptr;
    attend(r, row, scores + row * nkeys, present, r.out + row * r.out_size);
  }
}

// Per key: the key projection and the score; once: the query projection.
uint64_t flops(const OpNode& op, const OpSize& size) {
  const auto& a = std::get<AttentionAttrs>(op.attrs);
  const uint64_t keys = std::max<uint64_t>(1, size.in / static_cast<uint64_t>(std::max(1, a.key_size)));
  return flops_mul(flops_mul(2, flops_factor(a.hidden_size)),
                   flops_add(flops_mul(keys, flops_add(flops_factor(a.key_size), 2)), flops_factor(a.query_size)));
}

}  // namespace

const OpRegistration& register_additive_attention() {
  static const OpRegistration reg{OpKind::AdditiveAttention, check, prepare, run, flops};
  return reg;
}

}  // namespace trajrt
