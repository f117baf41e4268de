// AdditiveAttention on every kernel path against the double reference, over all keys
// and with the online encoder's key mask (op state), including a row with no key.
#include <gtest/gtest.h>

#include <algorithm>

#include "op_runner.h"
#include "reference.h"

namespace trajrt::testing {
namespace {

struct Attention {
  size_t rows, keys, ks, qs, hid;
  std::vector<float> W1, W2, v, query;
  std::vector<std::vector<float>> key;
};

Doubles attention_ref(const Attention& a, const std::vector<unsigned char>* mask) {
  Doubles out;
  for (size_t r = 0; r < a.rows; ++r) {
    const Doubles q = linear_ref(a.query.data() + r * a.qs, a.qs, a.W2, nullptr, a.hid);
    Doubles score(a.keys), o(a.ks, 0.0);
    double m = -INFINITY, total = 0;
    auto present = [&](size_t i) { return !mask || (*mask)[r * a.keys + i]; };
    for (size_t i = 0; i < a.keys; ++i) {
      const Doubles kp = linear_ref(a.key[i].data() + r * a.ks, a.ks, a.W1, nullptr, a.hid);
      double s = 0;
      for (size_t j = 0; j < a.hid; ++j) s += a.v[j] * std::tanh(kp[j] + q[j]);
      score[i] = s;
      if (present(i)) m = std::max(m, s);
    }
    for (size_t i = 0; i < a.keys; ++i) total += present(i) ? std::exp(score[i] - m) : 0.0;
    for (size_t i = 0; i < a.keys && m != -INFINITY; ++i)
      if (present(i))
        for (size_t j = 0; j < a.ks; ++j) o[j] += std::exp(score[i] - m) / total * a.key[i][r * a.ks + j];
    out.insert(out.end(), o.begin(), o.end());
  }
  return out;
}

void check_attention(const kernels::KernelTable& k, const Attention& a, const std::vector<unsigned char>* mask) {
  OpRunner op(OpKind::AdditiveAttention,
              AttentionAttrs{static_cast<int>(a.ks), static_cast<int>(a.qs), static_cast<int>(a.hid)});
  op.add_param({static_cast<int>(a.hid), static_cast<int>(a.ks)}, a.W1);
  op.add_param({static_cast<int>(a.hid), static_cast<int>(a.qs)}, a.W2);
  op.add_param({1, static_cast<int>(a.hid)}, a.v);
  op.add_input({static_cast<int>(a.qs)}, a.query);
  for (const auto& key : a.key) op.add_input({static_cast<int>(a.ks)}, key);
  op.set_output({static_cast<int>(a.ks)});
  ASSERT_TRUE(op.prepare(k, a.rows).ok());
  if (mask) op.state().key_mask = mask->data();
  op.run();
  EXPECT_LE(normalized_error(op.output(), attention_ref(a, mask)), 2e-6)
      << k.name << " keys " << a.keys << " ks " << a.ks << " hid " << a.hid << (mask ? " masked" : "");
}

class AdditiveAttentionOp : public ::testing::TestWithParam<const kernels::KernelTable*> {};

TEST_P(AdditiveAttentionOp, MatchesReferenceAroundTheTiles) {
  const kernels::KernelTable& k = *GetParam();
  const PathTiles t = tiles_of(k);
  std::mt19937 rng(6);
  for (size_t hid : sizes_around(t.vector))
    for (size_t keys : {1, 2, 5}) {
      Attention a{t.rows + 1,
                  keys,
                  t.vector + 1,
                  t.vector - 1,
                  hid,
                  random_floats(rng, hid * (t.vector + 1), 0.5f),
                  random_floats(rng, hid * (t.vector - 1), 0.5f),
                  random_floats(rng, hid),
                  {},
                  {}};
      a.query = random_floats(rng, a.rows * a.qs);
      for (size_t i = 0; i < keys; ++i) a.key.push_back(random_floats(rng, a.rows * a.ks));
      check_attention(k, a, nullptr);
      std::vector<unsigned char> mask(a.rows * keys);
      for (size_t i = 0; i < mask.size(); ++i) mask[i] = static_cast<unsigned char>(i % 3 != 1);
      std::fill(mask.begin(), mask.begin() + static_cast<long>(keys), 0);  // row 0: no key present
      check_attention(k, a, &mask);
    }
}

TRAJRT_ON_EVERY_KERNEL_PATH(AdditiveAttentionOp);

}  // namespace
}  // namespace trajrt::testing
