// OpRunner: runs one op kind without a model file or graph, the way TFLite Micro's
// kernels/kernel_runner.h runs one kernel's Prepare and Invoke on a private arena.
//
// The test describes the op (kind, attrs, params, input and output shapes per row),
// prepare() runs the kind's prepare (op_registration(kind)->prepare), packs the params
// it asks for with the kernel path under test and gives every operand and the scratch
// its own exactly-sized heap block (so ASan reports a write past any of them), and
// run() calls the kind's run function on them. With `bf16` the params the kind marks
// bf16 (OpPlan::bf16_params) are also packed in bf16, as GraphExecutor does for
// Precision::bf16 on a path with the bf16 product.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "trajrt/kernels/kernel_table.h"
#include "trajrt/model_graph.h"
#include "trajrt/ops/op.h"

namespace trajrt::testing {

// 64-byte aligned floats (as the executor's arena), exactly `n` of them.
class AlignedFloats {
 public:
  explicit AlignedFloats(size_t n)
      : n_(n), p_(static_cast<float*>(::operator new(std::max<size_t>(n, 1) * sizeof(float), std::align_val_t(64)))) {}
  ~AlignedFloats() { ::operator delete(p_, std::align_val_t(64)); }
  AlignedFloats(const AlignedFloats&) = delete;
  AlignedFloats& operator=(const AlignedFloats&) = delete;
  float* data() const { return p_; }
  size_t size() const { return n_; }

 private:
  size_t n_;
  float* p_;
};

inline std::vector<float> random_floats(std::mt19937& rng, size_t n, float scale = 1.f) {
  std::uniform_real_distribution<float> u(-scale, scale);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

inline size_t elements(const std::vector<int>& shape) {
  size_t n = 1;
  for (int d : shape) n *= static_cast<size_t>(d);
  return n;
}

class OpRunner {
 public:
  OpRunner(OpKind kind, OpAttrs attrs) {
    node_.kind = kind;
    node_.name = "op_under_test";
    node_.attrs = std::move(attrs);
  }

  // Params in the kind's order (schema/trajrt.fbs), PyTorch layout.
  void add_param(std::vector<int> shape, std::vector<float> data) {
    auto t = std::make_unique<TensorView>();
    t->shape = std::move(shape);
    t->size = elements(t->shape);
    storage_.push_back(std::make_unique<AlignedFloats>(t->size));
    std::copy(data.begin(), data.end(), storage_.back()->data());
    t->data = storage_.back()->data();
    node_.params.push_back(t.get());
    tensors_.push_back(std::move(t));
  }
  // Input i: per-row shape and [rows][elements(shape)] data.
  void add_input(std::vector<int> shape, std::vector<float> data) {
    in_shapes_.push_back(std::move(shape));
    in_data_.push_back(std::move(data));
  }
  void set_output(std::vector<int> shape) { out_shape_ = std::move(shape); }

  // The kind's prepare, the packing and the buffers for `rows` rows.
  Status prepare(const kernels::KernelTable& k, size_t rows, bool bf16 = false) {
    const OpRegistration* reg = op_registration(node_.kind);
    if (!reg || !reg->run) return Status::Unsupported("no run function");
    reg_ = reg;
    rows_ = rows;
    node_.inputs.clear();
    for (size_t i = 0; i < in_shapes_.size(); ++i) node_.inputs.push_back(static_cast<int>(i));
    node_.outputs = {static_cast<int>(in_shapes_.size())};
    OpPlan plan;
    TRAJRT_RETURN_IF_ERROR(reg->prepare(node_, plan));
    run_ = OpRun{};
    run_.op = &node_;
    run_.k = &k;
    for (size_t i = 0; i < in_shapes_.size(); ++i) {
      run_.in_size.push_back(elements(in_shapes_[i]));
      run_.in_shape.push_back(&in_shapes_[i]);
      run_.in.push_back(copy_of(in_data_[i], rows * run_.in_size[i]));
    }
    run_.out_size = elements(out_shape_);
    run_.out_shape = &out_shape_;
    run_.out = block(rows * run_.out_size);
    run_.scratch = plan.scratch_floats_per_row ? block(rows * plan.scratch_floats_per_row) : nullptr;
    run_.packed.assign(node_.params.size(), nullptr);
    for (size_t p : plan.packed_params) run_.packed[p] = pack(k, *node_.params[p]);
    run_.packed_bf16.assign(node_.params.size(), nullptr);
    if (bf16 && !k.linear_packed_bf16) return Status::Unsupported("the path has no bf16 product");
    if (bf16)
      for (size_t p : plan.bf16_params) run_.packed_bf16[p] = pack_bf16(k, *node_.params[p]);
    return Status::Ok();
  }

  void run(const int* first_history_index = nullptr) { reg_->run(run_, rows_, first_history_index); }
  OpState& state() { return run_.state; }
  std::vector<float> output() const { return {run_.out, run_.out + rows_ * run_.out_size}; }

 private:
  float* block(size_t n) {
    storage_.push_back(std::make_unique<AlignedFloats>(n));
    return storage_.back()->data();
  }
  float* copy_of(const std::vector<float>& v, size_t n) {
    float* p = block(n);
    EXPECT_EQ(v.size(), n) << "input data is not rows x elements";
    std::copy(v.begin(), v.begin() + static_cast<long>(std::min(n, v.size())), p);
    return p;
  }
  const float* pack(const kernels::KernelTable& k, const TensorView& t) {
    const size_t out = static_cast<size_t>(t.shape[0]), in = t.size / out;
    float* p = block(k.packed_floats(out, in));
    k.pack_linear(t.data, out, in, p);
    return p;
  }

  const uint16_t* pack_bf16(const kernels::KernelTable& k, const TensorView& t) {
    const size_t out = static_cast<size_t>(t.shape[0]), in = t.size / out;
    bf16_storage_.emplace_back(k.packed_bf16_words(out, in));
    k.pack_linear_bf16(t.data, out, in, bf16_storage_.back().data());
    return bf16_storage_.back().data();
  }

  OpNode node_;
  std::vector<std::unique_ptr<TensorView>> tensors_;
  std::vector<std::vector<uint16_t>> bf16_storage_;
  std::vector<std::unique_ptr<AlignedFloats>> storage_;
  std::vector<std::vector<int>> in_shapes_;
  std::vector<std::vector<float>> in_data_;
  std::vector<int> out_shape_;
  const OpRegistration* reg_ = nullptr;
  OpRun run_;
  size_t rows_ = 0;
};

// ||a - b|| / ||b|| (ggml test-backend-ops' normalized error), 0 when both are 0.
inline double normalized_error(const std::vector<float>& a, const std::vector<double>& b) {
  double num = 0, den = 0;
  for (size_t i = 0; i < b.size(); ++i) {
    const double d = static_cast<double>(a[i]) - b[i];
    num += d * d;
    den += b[i] * b[i];
  }
  if (den == 0) return std::sqrt(num);
  return std::sqrt(num / den);
}

// Every kernel path this CPU runs (avx512, avx2, scalar), for TEST_P.
inline std::vector<const kernels::KernelTable*> kernel_paths() {
  size_t n = 0;
  const kernels::KernelTable* const* t = kernels::available_kernels(&n);
  return {t, t + n};
}

// Runs the TEST_Ps of `suite` once per kernel path, named by the path.
#define TRAJRT_ON_EVERY_KERNEL_PATH(suite)                                                       \
  INSTANTIATE_TEST_SUITE_P(Paths, suite, ::testing::ValuesIn(::trajrt::testing::kernel_paths()), \
                           [](const auto& path) { return std::string(path.param->name); })

// Sizes around a path's tile t: below, equal, above and multiples of it.
inline std::vector<size_t> sizes_around(size_t t) {
  std::vector<size_t> s{1, t - 1, t, t + 1, 2 * t, 3 * t + 1};
  if (t == 1) s = {1, 2, 3};
  return s;
}

// The tiles of a path: its vector width (floats), its packed panel (output columns,
// simd_kernels.hpp make_table NV x W) and its row block (MR). The scalar path gets the
// avx2 tiles, so it walks the same sizes.
struct PathTiles {
  size_t vector, panel, rows;
};
inline PathTiles tiles_of(const kernels::KernelTable& k) {
  if (std::string(k.name) == "avx512") return {16, 64, 6};
  return {8, 16, 6};
}

}  // namespace trajrt::testing
