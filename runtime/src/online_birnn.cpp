#include "online_birnn.h"

#include <algorithm>
#include <cstring>
#include <string>

namespace trajrt::detail {

Status OnlineBiRnn::prepare(GraphDef& g, size_t stack_op, size_t lstm_op, const std::vector<int>& stack_edge,
                            size_t n_edges, size_t max_rows, size_t max_slots) {
  const OpNode& stack = g.ops[stack_op];
  OpNode& lstm = g.ops[lstm_op];
  const std::string who = "bi-rnn edge influence '" + lstm.name + "': ";
  if (stack.kind != OpKind::Stack || stack.outputs.size() != 1 || lstm.inputs.empty() ||
      lstm.inputs[0] != stack.outputs[0] || stack_edge.size() != stack.inputs.size() || stack.inputs.empty())
    return Status::Unsupported(who + "its LSTM does not read a Stack of the edge-type encodings");
  auto& a = std::get<LstmAttrs>(lstm.attrs);
  if (!a.bidirectional || a.initial_state)
    return Status::Unsupported(who + "not a bidirectional LSTM from a zero state");
  E_ = stack.inputs.size();
  seq_ = stack.outputs[0];
  const std::vector<int>& shape = g.values[static_cast<size_t>(seq_)].shape;
  if (E_ > 255 || shape.size() != 2 || static_cast<size_t>(shape[0]) != E_ || shape[1] != a.input_size)
    return Status::Unsupported(who + "the stacked encodings are not [edge types, LSTM input]");
  D_ = static_cast<size_t>(shape[1]);
  encoding_.assign(n_edges, -1);
  for (size_t k = 0; k < E_; ++k) {
    const int e = stack_edge[k];
    const int v = stack.inputs[k];
    if (e < 0 || static_cast<size_t>(e) >= n_edges || encoding_[static_cast<size_t>(e)] >= 0)
      return Status::Unsupported(who + "Stack input " + std::to_string(k) + " is not the encoding of one edge type");
    const std::vector<int>& s = g.values[static_cast<size_t>(v)].shape;
    if (s.size() != 1 || static_cast<size_t>(s[0]) != D_)
      return Status::Unsupported(who + "Stack input " + std::to_string(k) + " is not one encoding");
    encoding_[static_cast<size_t>(e)] = v;
  }
  a.start = LstmStart::FirstHistoryIndex;  // the packed sequence of this step's edge types
  stack_op_ = stack_op;
  order_.assign(max_slots * E_, 0);
  count_.assign(max_slots, 0);
  row_order_.assign(max_rows * E_, 0);
  first_.assign(max_rows, static_cast<int>(E_));
  active_ = true;
  return Status::Ok();
}

void OnlineBiRnn::update(size_t slot, size_t row, const unsigned char* present) {
  unsigned char* o = &order_[slot * E_];
  const size_t before = count_[slot];
  // Counter -=: a type without neighbours now is dropped, the others keep their places.
  size_t n = 0;
  for (size_t i = 0; i < before; ++i)
    if (present[o[i]]) o[n++] = o[i];
  const size_t kept = n;
  // Counter +=: a type that has neighbours again (or for the first time) goes to the end.
  for (size_t e = 0; e < encoding_.size(); ++e)
    if (present[e] && encoding_[e] >= 0 && std::find(o, o + kept, static_cast<unsigned char>(e)) == o + kept)
      o[n++] = static_cast<unsigned char>(e);
  count_[slot] = static_cast<unsigned char>(n);
  std::memcpy(&row_order_[row * E_], o, n);
  first_[row] = static_cast<int>(E_ - n);
}

void OnlineBiRnn::gather(GraphExecutor& ex, size_t rows) const {
  float* seq = ex.value(seq_);
  for (size_t b = 0; b < rows; ++b) {
    float* dst = seq + b * E_ * D_;
    const size_t first = static_cast<size_t>(first_[b]);
    std::fill(dst, dst + first * D_, 0.f);  // before the first index: not read
    for (size_t i = first; i < E_; ++i) {
      const unsigned char e = row_order_[b * E_ + (i - first)];
      std::memcpy(dst + i * D_, ex.value(encoding_[e]) + b * D_, D_ * sizeof(float));
    }
  }
}

}  // namespace trajrt::detail
