// LSTM on every kernel path against the double reference: one and two directions,
// the whole sequence or from each row's first_history_index, last hidden or final
// states, a carried state (the online encoder's op state); hidden sizes around each
// path's vector width, rows around its row block.
#include <gtest/gtest.h>

#include <algorithm>

#include "op_runner.h"
#include "reference.h"

namespace trajrt::testing {
namespace {

struct Direction {
  std::vector<float> W_ih, W_hh, b_ih, b_hh;
};

// One direction over rows t in [start, T) (or backwards), from (h, c).
void lstm_ref(const float* x, size_t T, size_t in, size_t H, const Direction& d, size_t start, bool backward,
              Doubles& h, Doubles& c) {
  for (size_t step = 0; step < T; ++step) {
    const size_t t = backward ? T - 1 - step : step;
    if (t < start) continue;
    const Doubles gi = linear_ref(x + t * in, in, d.W_ih, d.b_ih.data(), 4 * H);
    const Doubles gh = linear_ref(h, d.W_hh, d.b_hh, 4 * H);
    for (size_t j = 0; j < H; ++j) {
      const double i = sigmoid(gi[j] + gh[j]), f = sigmoid(gi[H + j] + gh[H + j]);
      const double g = std::tanh(gi[2 * H + j] + gh[2 * H + j]), o = sigmoid(gi[3 * H + j] + gh[3 * H + j]);
      c[j] = f * c[j] + i * g;
      h[j] = o * std::tanh(c[j]);
    }
  }
}

struct Case {
  size_t rows, T, in, H;
  bool bidirectional, from_fhi, final_states, carried;
};

void check_lstm(const kernels::KernelTable& k, const Case& cs, std::mt19937& rng) {
  const size_t dirs = cs.bidirectional ? 2 : 1, H = cs.H, in = cs.in;
  LstmAttrs a{static_cast<int>(in),
              static_cast<int>(H),
              cs.bidirectional,
              cs.from_fhi ? LstmStart::FirstHistoryIndex : LstmStart::Zero,
              cs.final_states ? LstmOutput::FinalStates : LstmOutput::LastHidden,
              false};
  OpRunner op(OpKind::LSTM, a);
  std::vector<Direction> d(dirs);
  for (Direction& di : d) {
    di = {random_floats(rng, 4 * H * in, 0.4f), random_floats(rng, 4 * H * H, 0.4f), random_floats(rng, 4 * H),
          random_floats(rng, 4 * H)};
    op.add_param({static_cast<int>(4 * H), static_cast<int>(in)}, di.W_ih);
    op.add_param({static_cast<int>(4 * H), static_cast<int>(H)}, di.W_hh);
    op.add_param({static_cast<int>(4 * H)}, di.b_ih);
    op.add_param({static_cast<int>(4 * H)}, di.b_hh);
  }
  const auto x = random_floats(rng, cs.rows * cs.T * in);
  op.add_input({static_cast<int>(cs.T), static_cast<int>(in)}, x);
  const size_t out = dirs * H * (cs.final_states ? 2 : 1);
  op.set_output({static_cast<int>(out)});
  ASSERT_TRUE(op.prepare(k, cs.rows).ok());
  std::vector<int> fhi(cs.rows);
  for (size_t r = 0; r < cs.rows; ++r) fhi[r] = static_cast<int>(r % cs.T);
  auto h0 = random_floats(rng, cs.rows * H), c0 = random_floats(rng, cs.rows * H);
  std::vector<float> carry_h = h0, carry_c = c0;
  if (cs.carried) {
    op.state().carry_h = carry_h.data();
    op.state().carry_c = carry_c.data();
  }
  op.run(fhi.data());

  Doubles expected, carried_h, carried_c;
  for (size_t r = 0; r < cs.rows; ++r) {
    const size_t start = cs.from_fhi ? static_cast<size_t>(fhi[r]) : 0;
    Doubles hf(H, 0.0), cf(H, 0.0), hb(H, 0.0), cb(H, 0.0);
    if (cs.carried) {
      hf.assign(h0.begin() + static_cast<long>(r * H), h0.begin() + static_cast<long>((r + 1) * H));
      cf.assign(c0.begin() + static_cast<long>(r * H), c0.begin() + static_cast<long>((r + 1) * H));
    }
    lstm_ref(x.data() + r * cs.T * in, cs.T, in, H, d[0], start, false, hf, cf);
    carried_h.insert(carried_h.end(), hf.begin(), hf.end());
    carried_c.insert(carried_c.end(), cf.begin(), cf.end());
    if (cs.bidirectional) lstm_ref(x.data() + r * cs.T * in, cs.T, in, H, d[1], start, true, hb, cb);
    expected.insert(expected.end(), hf.begin(), hf.end());
    if (cs.bidirectional) expected.insert(expected.end(), hb.begin(), hb.end());
    if (cs.final_states) expected.insert(expected.end(), cf.begin(), cf.end());
    if (cs.final_states && cs.bidirectional) expected.insert(expected.end(), cb.begin(), cb.end());
  }
  const std::string what = std::string(k.name) + " rows " + std::to_string(cs.rows) + " H " + std::to_string(H);
  EXPECT_LE(normalized_error(op.output(), expected), 1e-5) << what;
  if (cs.carried) {
    EXPECT_LE(normalized_error(carry_h, carried_h), 1e-5) << what << " carried h";
    EXPECT_LE(normalized_error(carry_c, carried_c), 1e-5) << what << " carried c";
  }
}

class LstmOp : public ::testing::TestWithParam<const kernels::KernelTable*> {};

TEST_P(LstmOp, MatchesReferenceAroundTheTiles) {
  const kernels::KernelTable& k = *GetParam();
  const PathTiles t = tiles_of(k);
  std::mt19937 rng(2);
  for (size_t H : sizes_around(t.vector))
    for (size_t rows : {size_t{1}, t.rows, t.rows + 1})
      check_lstm(k, {rows, 4, t.vector + 1, H, false, true, false, false}, rng);
}

TEST_P(LstmOp, DirectionsOutputsAndCarriedState) {
  const kernels::KernelTable& k = *GetParam();
  const PathTiles t = tiles_of(k);
  std::mt19937 rng(3);
  const size_t rows = t.rows + 1, H = t.vector + 1;
  check_lstm(k, {rows, 5, 6, H, true, false, false, false}, rng);  // bidirectional, last hidden
  check_lstm(k, {rows, 5, 6, H, true, false, true, false}, rng);   // bidirectional, final states
  check_lstm(k, {rows, 5, 6, H, false, true, true, false}, rng);   // from first_history_index, final states
  check_lstm(k, {rows, 1, 6, H, false, false, false, true}, rng);  // one step from a carried state (online)
}

// The incremental bi-rnn influence reads a packed sequence from first_history_index in both
// directions (runtime/src/online_birnn.cpp; its values are checked by online_birnn_test).
TEST(LstmOpPrepare, AcceptsBidirectionalFromFirstHistoryIndex) {
  OpRunner op(OpKind::LSTM, LstmAttrs{2, 2, true, LstmStart::FirstHistoryIndex, LstmOutput::LastHidden, false});
  for (int i = 0; i < 8; ++i) op.add_param({8, 2}, std::vector<float>(16));
  op.add_input({3, 2}, std::vector<float>(6));
  op.set_output({4});
  const Status s = op.prepare(kernels::scalar_kernels(), 1);
  EXPECT_TRUE(s.ok()) << s;
}

TRAJRT_ON_EVERY_KERNEL_PATH(LstmOp);

}  // namespace
}  // namespace trajrt::testing
