// The mismatch warnings (tools/data/scene_model_check.h): a scene at another dt and a
// data set whose standardization differs from the model's warn, one line each; the
// five processed ETH/UCY environments (the released models' own data) do not.
#include <gtest/gtest.h>

#include <string>

#include "../graph/test_files.h"
#include "evaluation.h"
#include "scene_model_check.h"
#include "trajectron_pickle_reader.h"

namespace trajrt::data {
namespace {

std::shared_ptr<const Model> eth_vel() {
  auto m = Model::load(testing::model_path("eth_vel"));
  EXPECT_TRUE(m.ok()) << m.status();
  return m.ok() ? *m : nullptr;
}

std::vector<OwnedScene> processed(const std::string& set) {
  auto scenes = read_trajectron_pickle(std::string(TRAJRT_SHARED_DIR) + "/trajectron/processed/" + set + "_test.pkl");
  EXPECT_TRUE(scenes.ok()) << scenes.status();
  return scenes.ok() ? std::move(scenes).value() : std::vector<OwnedScene>{};
}

// The first scene of the processed ETH test set, which matches eth_vel.
OwnedScene eth_scene() {
  std::vector<OwnedScene> scenes = processed("eth");
  EXPECT_FALSE(scenes.empty());
  return scenes.empty() ? OwnedScene{} : std::move(scenes[0]);
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(SceneModelCheck, TheProcessedDataSetsMatchTheReleasedModel) {
  auto model = eth_vel();
  ASSERT_TRUE(model);
  for (const char* set : {"eth", "hotel", "univ", "zara1", "zara2"}) {
    for (const OwnedScene& scene : processed(set)) {
      EXPECT_EQ(scene.statistics.size(), 6u) << set;  // (position|velocity|acceleration) x (x|y)
      EXPECT_TRUE(scene_model_mismatches(*model, scene).empty())
          << set << ": " << scene_model_mismatches(*model, scene)[0];
    }
  }
}

TEST(SceneModelCheck, AnotherDtWarnsOnce) {
  auto model = eth_vel();
  ASSERT_TRUE(model);
  OwnedScene scene = eth_scene();
  scene.dt = 0.5;
  const auto warnings = scene_model_mismatches(*model, scene);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_TRUE(contains(warnings[0], "the scene's dt is 0.5 s")) << warnings[0];
  EXPECT_TRUE(contains(warnings[0], "trained at dt 0.4 s")) << warnings[0];
  EXPECT_EQ(warnings[0].find('\n'), std::string::npos);
  // The model's own float32 dt and the pickle's 0.4 are the same dt.
  EXPECT_TRUE(dt_mismatches(*model, 0.4).empty());
  EXPECT_EQ(dt_mismatches(*model, 0.2).size(), 1u);
}

TEST(SceneModelCheck, AnEvaluatedDataSetSaysEachMismatchOnce) {
  auto model = eth_vel();
  ASSERT_TRUE(model);
  std::vector<OwnedScene> scenes = processed("univ");  // two scenes
  ASSERT_EQ(scenes.size(), 2u);
  EXPECT_TRUE(eval::dataset_mismatches(*model, scenes).empty());
  for (OwnedScene& scene : scenes) scene.dt = 0.5;
  const auto warnings = eval::dataset_mismatches(*model, scenes);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_TRUE(contains(warnings[0], "dt is 0.5 s")) << warnings[0];
}

TEST(SceneModelCheck, OtherStatisticsWarnNamingTypeAndEntry) {
  auto model = eth_vel();
  ASSERT_TRUE(model);
  OwnedScene scene = eth_scene();
  for (StateStatistics& st : scene.statistics)
    if (st.quantity == "velocity" && st.axis == "x") st.std = 3;
  auto warnings = scene_model_mismatches(*model, scene);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_TRUE(contains(warnings[0], "agent type PEDESTRIAN")) << warnings[0];
  EXPECT_TRUE(contains(warnings[0], "velocity x: mean 0 std 2 (the data set's: mean 0 std 3)")) << warnings[0];
  EXPECT_FALSE(contains(warnings[0], "velocity y")) << warnings[0];

  // Statistics of a type the scene does not hold are not the scene's business.
  for (OwnedAgent& a : scene.agents) a.type = "VEHICLE";
  EXPECT_TRUE(scene_model_mismatches(*model, scene).empty());
}

}  // namespace
}  // namespace trajrt::data
