// The resource budget at load (trajrt/model_budget.h): the figures of real models, and a
// model over a limit the caller sets refused with a message naming the figure and the limit.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "test_files.h"
#include "trajrt/inspect.h"
#include "trajrt/model.h"

namespace trajrt {
namespace {

using testing::model_path;

std::shared_ptr<const Model> load(const std::string& name, const LoadOptions& options = {}) {
  auto m = Model::load(model_path(name), options);
  EXPECT_TRUE(m.ok()) << m.status();
  return m.ok() ? *m : nullptr;
}

TEST(ModelBudget, ReleasedModelsAreFarWithinTheDefaults) {
  for (const char* name : {"eth_vel", "int_ee_me", "robot"}) {
    SCOPED_TRACE(name);
    const auto m = load(name);
    ASSERT_TRUE(m);
    const ModelBudget& b = m->budget;
    EXPECT_FALSE(b.agent_type.empty());
    // eth_vel: history LSTM 32 over 8 steps, edge LSTMs, attention, 25 modes x 12 GRU steps of 128.
    EXPECT_GT(b.flops_per_agent, 1'000'000u);
    EXPECT_LT(b.flops_per_agent, LoadOptions{}.max_flops_per_agent);
    EXPECT_LT(b.flops_per_agent_one_mode, b.flops_per_agent);
    EXPECT_GT(b.bytes_per_agent, 10'000u);
    EXPECT_LT(b.bytes_per_agent, LoadOptions{}.max_bytes_per_agent);
  }
}

TEST(ModelBudget, LimitsAreSettableAndRefuseWithAClearMessage) {
  const auto m = load("eth_vel");
  ASSERT_TRUE(m);
  const ModelBudget b = m->budget;
  LoadOptions exact;
  exact.max_bytes_per_agent = b.bytes_per_agent;
  exact.max_flops_per_agent = b.flops_per_agent;
  EXPECT_TRUE(load("eth_vel", exact));

  LoadOptions flops = exact;
  flops.max_flops_per_agent = b.flops_per_agent - 1;
  auto refused = Model::load(model_path("eth_vel"), flops);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::capacity_exceeded);
  const std::string flops_message = refused.status().message();
  EXPECT_NE(flops_message.find(std::to_string(b.flops_per_agent) + " FLOPs per predicted agent"), std::string::npos)
      << flops_message;
  EXPECT_NE(flops_message.find("limit is " + std::to_string(b.flops_per_agent - 1)), std::string::npos);
  EXPECT_NE(flops_message.find("max_flops_per_agent"), std::string::npos);

  LoadOptions bytes = exact;
  bytes.max_bytes_per_agent = 1024;
  const testing::Bytes file = testing::read_bytes(model_path("eth_vel"));
  auto from_bytes = Model::load_from_bytes(file.data(), file.size(), bytes);
  ASSERT_FALSE(from_bytes.ok());
  EXPECT_EQ(from_bytes.status().code(), StatusCode::capacity_exceeded);
  EXPECT_NE(from_bytes.status().message().find(std::to_string(b.bytes_per_agent) + " value bytes per predicted agent"),
            std::string::npos)
      << from_bytes.status();
  EXPECT_NE(from_bytes.status().message().find("max_bytes_per_agent"), std::string::npos);
}

TEST(ModelBudget, InspectPrintsBothFigures) {
  const auto m = load("eth_vel");
  ASSERT_TRUE(m);
  std::ostringstream text, json;
  print_model_summary(*m, text);
  print_model_summary_json(*m, json);
  EXPECT_NE(text.str().find(std::to_string(m->budget.bytes_per_agent) + " value bytes per predicted agent"),
            std::string::npos);
  EXPECT_NE(text.str().find(std::to_string(m->budget.flops_per_agent) + " FLOPs per agent with all 25 modes"),
            std::string::npos);
  EXPECT_NE(json.str().find("\"flops_per_agent\": " + std::to_string(m->budget.flops_per_agent)), std::string::npos);
  EXPECT_NE(json.str().find("\"bytes_per_agent\": " + std::to_string(m->budget.bytes_per_agent)), std::string::npos);
}

}  // namespace
}  // namespace trajrt
