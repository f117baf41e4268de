// print_model_summary / print_model_summary_json on the nuScenes models that
// use the optional encoder parts: the map CNN (int_ee_me) and the robot-future
// encoder (robot).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <sstream>

#include "test_files.h"
#include "trajrt/inspect.h"
#include "trajrt/model_graph.h"

namespace trajrt {
namespace {

std::shared_ptr<const Model> load(const std::string& name) {
  auto model = Model::load(testing::model_path(name));
  EXPECT_TRUE(model.ok()) << model.status();
  return model.ok() ? *model : nullptr;
}

std::string summary(const Model& m) {
  std::ostringstream os;
  print_model_summary(m, os);
  return os.str();
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

TEST(InspectTest, MapEncoderModelShowsConvolutions) {
  auto m = load("int_ee_me");
  ASSERT_TRUE(m);
  const std::string text = summary(*m);
  EXPECT_TRUE(contains(text, "map encoder:")) << text;
  EXPECT_TRUE(contains(text, "Conv2d 'VEHICLE/map_encoder/convs.0'"));
  EXPECT_TRUE(contains(text, "(MapPatch)"));
  EXPECT_TRUE(contains(text, "graph dynamics initializer"));
  const AgentModel* vehicle = m->graph().find_agent("VEHICLE");
  ASSERT_NE(vehicle, nullptr);
  EXPECT_TRUE(vehicle->map_encoder.has_value());
  EXPECT_GE(vehicle->encoder.find_input(ValueRole::MapPatch), 0);
}

TEST(InspectTest, RobotModelShowsBidirectionalRobotFutureEncoder) {
  auto m = load("robot");
  ASSERT_TRUE(m);
  const std::string text = summary(*m);
  EXPECT_TRUE(contains(text, "LSTM 'robot_future_encoder' (input 8, hidden 32, bidirectional")) << text;
  EXPECT_TRUE(contains(text, "(RobotFuture)"));
  // Structured check of the same fact.
  bool found = false;
  for (const AgentModel& a : m->graph().agents) {
    for (const OpNode& op : a.encoder.ops) {
      const auto* attrs = std::get_if<LstmAttrs>(&op.attrs);
      if (op.kind == OpKind::LSTM && attrs && attrs->bidirectional &&
          a.encoder.values[static_cast<size_t>(op.inputs[0])].role == ValueRole::RobotFuture) {
        found = true;
      }
    }
  }
  EXPECT_TRUE(found);
}

TEST(InspectTest, SummaryListsHyperparametersAndCounts) {
  auto m = load("eth_vel");
  ASSERT_TRUE(m);
  const std::string text = summary(*m);
  for (const char* field : {"prediction_horizon", "maximum_history_length", "edge_influence_combine",
                            "edge_addition_filter", "log_p_yt_xz_max", "attention radius PEDESTRIAN->PEDESTRIAN"}) {
    EXPECT_TRUE(contains(text, field)) << field;
  }
  EXPECT_TRUE(contains(text, "parameters: " + std::to_string(m->inference_parameter_count()) + " used by inference, " +
                                 std::to_string(m->total_parameter_count())));
}

TEST(InspectTest, JsonIsValidAndComplete) {
  auto m = load("robot");
  ASSERT_TRUE(m);
  std::ostringstream os;
  print_model_summary_json(*m, os);
  const auto j = nlohmann::json::parse(os.str(), nullptr, /*allow_exceptions=*/false);
  ASSERT_FALSE(j.is_discarded());
  EXPECT_EQ(j["parameters"]["inference"].get<size_t>(), m->inference_parameter_count());
  EXPECT_EQ(j["hyperparameters"]["prediction_horizon"].get<int>(), m->hyperparameters.prediction_horizon);
  EXPECT_EQ(j["agents"].size(), m->graph().agents.size());
  EXPECT_FALSE(j["agents"][0]["encoder"]["ops"].empty());
  EXPECT_EQ(j["options"]["latent"], "N=1 x K=25 (25 joint modes)");
  EXPECT_EQ(j["joint_latent_modes"].get<int>(), 25);
  EXPECT_EQ(j["agents"][0]["options"]["dynamics"].get<std::string>().rfind("Unicycle (distribution true)", 0), 0u);
}

TEST(InspectTest, JointLatentModesIsKToTheN) {
  Hyperparameters h;
  h.latent_n = 2, h.latent_k = 5;
  EXPECT_EQ(joint_latent_modes(h), 25u);
  h.latent_n = 3, h.latent_k = 4;
  EXPECT_EQ(joint_latent_modes(h), 64u);
  h.latent_n = 1, h.latent_k = 25;
  EXPECT_EQ(joint_latent_modes(h), 25u);
  h.latent_n = 64, h.latent_k = 2;  // 2^64 does not fit
  EXPECT_EQ(joint_latent_modes(h), std::numeric_limits<uint64_t>::max());
  h.latent_n = 63;
  EXPECT_EQ(joint_latent_modes(h), uint64_t{1} << 63);
}

std::string option(const std::vector<ModelOption>& options, const std::string& name) {
  for (const ModelOption& o : options)
    if (o.name == name) return o.text;
  return "(missing " + name + ")";
}

TEST(InspectTest, OptionsInWordsFollowTheGraphs) {
  auto robot = load("robot");
  auto eth = load("eth_vel");
  ASSERT_TRUE(robot && eth);
  const auto r = describe_model_options(*robot);
  EXPECT_EQ(option(r, "agent types"), "VEHICLE predicted (PEDESTRIAN a neighbour only)");
  EXPECT_EQ(option(r, "robot future"),
            "the VEHICLE robot's next 6 steps (VEHICLE: bidirectional LSTM, hidden 32, each step fed to the decoder)");
  EXPECT_EQ(option(r, "horizon"), "6 steps (3 s)");
  const auto vehicle = describe_agent_options(robot->graph().agents[0]);
  EXPECT_EQ(option(vehicle, "map encoder").rfind("3x100x100 patch around the agent", 0), 0u)
      << option(vehicle, "map encoder");
  const auto e = describe_model_options(*eth);
  EXPECT_EQ(option(e, "robot future"), "none");
  EXPECT_EQ(option(e, "edge influence"), "attention");
  EXPECT_EQ(option(e, "edge state combine"), "sum");
  EXPECT_EQ(option(e, "p(z|x)"), "MLP, hidden 32");
  EXPECT_EQ(option(e, "history"), "up to 7 steps before t (2.8 s), at least 1");
  EXPECT_EQ(option(describe_agent_options(eth->graph().agents[0]), "dynamics"),
            "SingleIntegrator (distribution false)");
  EXPECT_EQ(option(describe_agent_options(eth->graph().agents[0]), "map encoder"), "none");
}

}  // namespace
}  // namespace trajrt
