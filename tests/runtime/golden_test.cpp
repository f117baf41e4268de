// The six pedestrian models against the original Trajectron++ outputs
// (../shared/trajectron/goldens): every field within the tolerances of
// tools/golden/golden_check.h. Prints the max error per field and model.
#include <gtest/gtest.h>

#include <iostream>
#include <tuple>
#include <vector>

#include "../graph/test_files.h"
#include "golden_check.h"
#include "trajrt/kernels/kernel_table.h"

namespace trajrt {
namespace {

struct GoldenCaseFile {
  const char* model;
  const char* file;
};

// Every golden on every kernel path this CPU has.
class PedestrianGoldens : public ::testing::TestWithParam<std::tuple<GoldenCaseFile, const char*>> {};

std::vector<const char*> kernel_paths() {
  size_t n = 0;
  const kernels::KernelTable* const* t = kernels::available_kernels(&n);
  std::vector<const char*> names;
  for (size_t i = 0; i < n; ++i) names.push_back(t[i]->name);
  return names;
}

TEST_P(PedestrianGoldens, EveryFieldWithinTolerance) {
  const GoldenCaseFile& g = std::get<0>(GetParam());
  const char* path_name = std::get<1>(GetParam());
  auto model = Model::load(testing::model_path(g.model));
  ASSERT_TRUE(model.ok()) << model.status();
  const std::string path = std::string(TRAJRT_SHARED_DIR) + "/trajectron/goldens/" + g.model + "/" + g.file;
  auto golden = golden::GoldenFile::load(path);
  ASSERT_TRUE(golden.ok()) << golden.status();
  ASSERT_EQ(golden->cases.size(), 150u);
  auto result = golden::check_golden(*model, *golden, path_name);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->kernel_path, path_name);
  std::cout << result->to_text();
  for (const char* field : {"x_st", "states_st", "edge_scaling", "neighbor_ids", "x_enc", "pz", "ml", "modes"}) {
    bool found = false;
    for (const auto& f : result->fields) found |= f.name == field;
    EXPECT_TRUE(found) << "field " << field << " was not compared";
  }
  for (const auto& f : result->fields)
    EXPECT_LE(f.max_error, f.tolerance) << g.model << " " << f.name << " worst at " << f.worst_case;
}

INSTANTIATE_TEST_SUITE_P(
    Models, PedestrianGoldens,
    ::testing::Combine(::testing::Values(GoldenCaseFile{"eth_vel", "eth_test_biwi_eth.json"},
                                         GoldenCaseFile{"eth_attention_radius_3", "eth_test_biwi_eth.json"},
                                         GoldenCaseFile{"hotel_vel", "hotel_test_biwi_hotel.json"},
                                         GoldenCaseFile{"hotel_attention_radius_3", "hotel_test_biwi_hotel.json"},
                                         GoldenCaseFile{"zara1_vel", "zara1_test_crowds_zara01.json"},
                                         GoldenCaseFile{"zara1_attention_radius_3", "zara1_test_crowds_zara01.json"}),
                       ::testing::ValuesIn(kernel_paths())),
    [](const ::testing::TestParamInfo<std::tuple<GoldenCaseFile, const char*>>& param) {
      return std::string(std::get<0>(param.param).model) + "_" + std::get<1>(param.param);
    });

// The position-distribution models must also have compared their ml_gmm.
TEST(PedestrianGoldens, DistributionModelsCompareTheirGmm) {
  auto model = Model::load(testing::model_path("eth_attention_radius_3"));
  ASSERT_TRUE(model.ok()) << model.status();
  auto golden = golden::GoldenFile::load(std::string(TRAJRT_SHARED_DIR) +
                                         "/trajectron/goldens/eth_attention_radius_3/eth_test_biwi_eth.json");
  ASSERT_TRUE(golden.ok()) << golden.status();
  auto result = golden::check_golden(*model, *golden);
  ASSERT_TRUE(result.ok()) << result.status();
  int gmm_fields = 0;
  for (const auto& f : result->fields)
    gmm_fields += (f.name == "ml_gmm_mus" || f.name == "ml_gmm_cov") && f.compared > 0;
  EXPECT_EQ(gmm_fields, 2);
}

}  // namespace
}  // namespace trajrt
