// The opt-in bf16 decoder (PredictorOptions::precision = bf16) on the ETH scene against
// the goldens, which stay the fp32 contract: the errors of ml and modes are held to a
// loose bound (docs/results/bf16.md: measured max 3.8e-3 m ml, 5.6e-3 m modes, p99
// 2.1e-3 / 2.3e-3 m), the encoder's pz is untouched, and a path without the bf16 product
// runs fp32 with a note.
#include <gtest/gtest.h>

#include <iostream>
#include <string>

#include "../graph/test_files.h"
#include "golden_check.h"
#include "trajrt/kernels/kernel_table.h"
#include "trajrt/predictor.h"
#include "trajrt/trajrt.h"

namespace trajrt {
namespace {

constexpr double kBf16MaxError = 1e-2;  // m, ml and modes: about twice the measured max
constexpr double kBf16P99Error = 5e-3;  // m: about twice the measured p99

const golden::FieldResult* field(const golden::CheckResult& r, const std::string& name) {
  for (const auto& f : r.fields)
    if (f.name == name) return &f;
  return nullptr;
}

TEST(Bf16Predictor, EthSceneWithinTheDocumentedBoundOfTheGoldens) {
  auto model = Model::load(testing::model_path("eth_vel"));
  ASSERT_TRUE(model.ok()) << model.status();
  auto golden =
      golden::GoldenFile::load(std::string(TRAJRT_SHARED_DIR) + "/trajectron/goldens/eth_vel/eth_test_biwi_eth.json");
  ASSERT_TRUE(golden.ok()) << golden.status();
  // The fastest path when it has the bf16 product, else the scalar emulation.
  const char* path = kernels::select_kernels()->linear_packed_bf16 ? nullptr : "scalar";
  auto r = golden::check_golden(*model, *golden, path, Precision::bf16);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->precision, "bf16");
  for (const char* name : {"ml", "modes"}) {
    const golden::FieldResult* f = field(*r, name);
    ASSERT_NE(f, nullptr) << name;
    std::cout << r->kernel_path << " bf16 " << name << ": max " << f->max_error << " m, p99 " << f->p99_error()
              << " m over " << f->compared << " values\n";
    EXPECT_LE(f->max_error, kBf16MaxError) << name;
    EXPECT_LE(f->p99_error(), kBf16P99Error) << name;
    EXPECT_GT(f->max_error, 0.0) << name << ": bf16 changed nothing (did it run?)";
  }
  const golden::FieldResult* pz = field(*r, "pz");
  ASSERT_NE(pz, nullptr);
  EXPECT_TRUE(pz->ok()) << "the encoder is fp32 either way: pz " << pz->max_error;
}

TEST(Bf16Predictor, PathWithoutTheBf16ProductRunsFp32WithANote) {
  auto model = Model::load(testing::model_path("eth_vel"));
  ASSERT_TRUE(model.ok()) << model.status();
  size_t n = 0;
  const kernels::KernelTable* const* all = kernels::available_kernels(&n);
  for (size_t i = 0; i < n; ++i) {
    PredictorOptions o;
    o.kernel_path = all[i]->name;
    o.precision = Precision::bf16;
    auto p = Predictor::create(*model, o);
    ASSERT_TRUE(p.ok()) << p.status();
    const bool has = all[i]->linear_packed_bf16 != nullptr;
    EXPECT_EQ((*p)->precision(), has ? Precision::bf16 : Precision::fp32) << all[i]->name;
    EXPECT_EQ((*p)->precision_note().empty(), has) << all[i]->name;
    o.precision = Precision::fp32;
    auto q = Predictor::create(*model, o);
    ASSERT_TRUE(q.ok()) << q.status();
    EXPECT_EQ((*q)->precision(), Precision::fp32);
    EXPECT_TRUE((*q)->precision_note().empty());
  }
}

TEST(Bf16Predictor, CApiAsksForThePrecisionInItsOwnCall) {
  trajrt_model* model = nullptr;
  char error[256] = "";
  ASSERT_EQ(trajrt_model_load(testing::model_path("eth_vel").c_str(), &model, error, sizeof error), TRAJRT_OK) << error;
  const bool has = kernels::select_kernels()->linear_packed_bf16 != nullptr;
  trajrt_predictor* p = nullptr;
  ASSERT_EQ(trajrt_predictor_create_with_precision(model, nullptr, TRAJRT_PRECISION_BF16, &p, error, sizeof error),
            TRAJRT_OK)
      << error;
  EXPECT_EQ(trajrt_predictor_precision(p), has ? TRAJRT_PRECISION_BF16 : TRAJRT_PRECISION_FP32);
  trajrt_predictor_destroy(p);
  ASSERT_EQ(trajrt_predictor_create(model, nullptr, &p, error, sizeof error), TRAJRT_OK) << error;
  EXPECT_EQ(trajrt_predictor_precision(p), TRAJRT_PRECISION_FP32);  // the default stays the contract
  trajrt_predictor_destroy(p);
  EXPECT_EQ(trajrt_predictor_create_with_precision(model, nullptr, 7, &p, error, sizeof error),
            TRAJRT_INVALID_ARGUMENT);
  EXPECT_EQ(p, nullptr);
  EXPECT_NE(std::string(error).find("precision 7"), std::string::npos) << error;
  trajrt_model_destroy(model);
}

// The online predictor's C calls, as the offline ones above.
TEST(Bf16Predictor, CApiOnlinePredictorAsksForThePrecisionInItsOwnCall) {
  trajrt_model* model = nullptr;
  char error[256] = "";
  ASSERT_EQ(trajrt_model_load(testing::model_path("eth_vel").c_str(), &model, error, sizeof error), TRAJRT_OK) << error;
  const bool has = kernels::select_kernels()->linear_packed_bf16 != nullptr;
  trajrt_online_predictor* p = nullptr;
  ASSERT_EQ(
      trajrt_online_predictor_create_with_precision(model, nullptr, TRAJRT_PRECISION_BF16, &p, error, sizeof error),
      TRAJRT_OK)
      << error;
  EXPECT_EQ(trajrt_online_predictor_precision(p), has ? TRAJRT_PRECISION_BF16 : TRAJRT_PRECISION_FP32);
  trajrt_online_predictor_destroy(p);
  ASSERT_EQ(trajrt_online_predictor_create(model, nullptr, &p, error, sizeof error), TRAJRT_OK) << error;
  EXPECT_EQ(trajrt_online_predictor_precision(p), TRAJRT_PRECISION_FP32);
  trajrt_online_predictor_destroy(p);
  EXPECT_EQ(trajrt_online_predictor_create_with_precision(model, nullptr, -1, &p, error, sizeof error),
            TRAJRT_INVALID_ARGUMENT);
  EXPECT_EQ(p, nullptr);
  EXPECT_NE(std::string(error).find("trajrt_online_predictor_create: precision -1"), std::string::npos) << error;
  EXPECT_EQ(trajrt_online_predictor_precision(nullptr), TRAJRT_PRECISION_FP32);
  trajrt_model_destroy(model);
}

}  // namespace
}  // namespace trajrt
