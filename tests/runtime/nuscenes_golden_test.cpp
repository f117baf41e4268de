// The four nuScenes models (vehicles, pedestrians, maps, robot future) against the
// original's goldens on the synthetic scenes: every field within the one contract of
// tools/golden/golden_check.h (vehicle trajectories against the *_f64 fields).
#include <gtest/gtest.h>

#include <iostream>

#include "../graph/test_files.h"
#include "golden_check.h"

namespace trajrt {
namespace {

struct NusCase {
  const char* model;
  const char* scene;
};

class NuScenesGoldens : public ::testing::TestWithParam<NusCase> {};

TEST_P(NuScenesGoldens, FieldsWithinTolerance) {
  const NusCase& c = GetParam();
  auto model = Model::load(testing::model_path(c.model));
  ASSERT_TRUE(model.ok()) << model.status();
  auto golden = golden::GoldenFile::load(std::string(TRAJRT_SHARED_DIR) + "/trajectron/goldens/" + c.model + "/" +
                                         c.scene + ".json");
  ASSERT_TRUE(golden.ok()) << golden.status();
  auto result = golden::check_golden(*model, *golden);
  ASSERT_TRUE(result.ok()) << result.status();
  std::cout << result->to_text();
  bool saw_map = false, saw_robot = false, saw_f64 = false;
  for (const auto& f : result->fields) {
    saw_map |= f.name == "map_encoding";
    saw_robot |= f.name == "robot_future_st";
    saw_f64 |= f.name == "ml_f64";
    EXPECT_LE(f.max_error, f.tolerance) << c.model << " " << c.scene << " " << f.name << " at " << f.worst_case;
  }
  EXPECT_TRUE(result->ok());
  const std::string m = c.model;
  EXPECT_EQ(saw_map, m == "int_ee_me" || m == "robot");
  EXPECT_EQ(saw_robot, m == "robot");
  EXPECT_EQ(saw_f64, m != "vel_ee");  // the unicycle models' vehicles are judged by the float64 twins
}

// A Unicycle case without its float64 twins cannot be judged: bad input, not a pass.
TEST(NuScenesGoldenInput, UnicycleCaseWithoutFloat64TwinsIsRefused) {
  auto model = Model::load(testing::model_path("int_ee"));
  ASSERT_TRUE(model.ok()) << model.status();
  const std::string path = std::string(TRAJRT_SHARED_DIR) + "/trajectron/goldens/int_ee/synA_curve.json";
  for (int strip = 0; strip < 3; ++strip) {
    auto golden = golden::GoldenFile::load(path);
    ASSERT_TRUE(golden.ok()) << golden.status();
    size_t vehicles = 0;
    for (golden::GoldenCase& c : golden->cases) {
      if (c.ml_f64.empty()) continue;
      ++vehicles;
      if (strip == 0) c.ml_f64 = {};
      if (strip == 1) c.modes_f64 = {};
      if (strip == 2) c.ml_gmm_f64_mus = {};
    }
    ASSERT_GT(vehicles, 0u);
    auto result = golden::check_golden(*model, *golden);
    ASSERT_FALSE(result.ok()) << "stripped twin " << strip;
    EXPECT_EQ(result.status().code(), StatusCode::invalid_argument);
    EXPECT_NE(result.status().message().find("float64 twins"), std::string::npos) << result.status();
  }
}

INSTANTIATE_TEST_SUITE_P(Models, NuScenesGoldens,
                         ::testing::Values(NusCase{"vel_ee", "synA_intersection"}, NusCase{"vel_ee", "synA_curve"},
                                           NusCase{"vel_ee", "synA_tjunction"}, NusCase{"int_ee", "synA_intersection"},
                                           NusCase{"int_ee", "synA_curve"}, NusCase{"int_ee", "synA_tjunction"},
                                           NusCase{"int_ee_me", "synA_intersection"},
                                           NusCase{"int_ee_me", "synA_curve"}, NusCase{"int_ee_me", "synA_tjunction"},
                                           NusCase{"robot", "synA_intersection"}, NusCase{"robot", "synA_curve"},
                                           NusCase{"robot", "synA_tjunction"}),
                         [](const ::testing::TestParamInfo<NusCase>& p) {
                           return std::string(p.param.model) + "_" + p.param.scene;
                         });

}  // namespace
}  // namespace trajrt
