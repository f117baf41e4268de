// FLOP counts after the load-time rewrites (trajrt/graph_flops.h): eth_vel's, term by term
// from its sizes, and for all joint modes at most the as-written budget (one mode may cost
// more: the step-0 table's U·x once per agent can exceed one row's W_hh·h0).
#include <gtest/gtest.h>

#include <string>

#include "test_files.h"
#include "trajrt/graph_flops.h"
#include "trajrt/model.h"

namespace trajrt {
namespace {

std::shared_ptr<const Model> load(const std::string& name) {
  auto m = Model::load(testing::model_path(name));
  EXPECT_TRUE(m.ok()) << m.status();
  return m.ok() ? *m : nullptr;
}

TEST(ExecutedFlops, EthVelAsTheRewrittenDecoderRunsIt) {
  const auto m = load("eth_vel");
  ASSERT_TRUE(m);
  const AgentModel& a = m->graph().agents[0];
  const ExecutedFlops f = executed_flops(*m, a);
  // eth_vel: z one-hot of 25 (one latent), x 64, action 2, GRU hidden 128, 12 steps; five head rows
  // (mus, log_sigmas, corrs: the one GMM component's log_pis is not computed, graph_rewrites.h).
  const uint64_t H = 128, H3 = 3 * H, X = 64, Z = 25, A = 2, PH = 12;
  const uint64_t initial = (Z + X) /* Concat */ + 2 * H * (Z + X) + 2 * A * 6 /* state_action */;
  const uint64_t step = 2 * H3 * (A + H) /* GRU: the action's columns and W_hh h */ + 2 * 5 * H + 1 /* Tanh */;
  const uint64_t gathers = H3 /* W_ih's z column */ + H3 /* the step-0 table's z row */;
  EXPECT_EQ(f.per_row, initial + PH * step - 2 * H3 * H /* step 0's W_hh h0 */ + gathers);
  const uint64_t sequence = static_cast<uint64_t>(m->hyperparameters.maximum_history_length) + 1;
  EXPECT_EQ(f.per_agent, graph_flops(a.encoder, sequence) + 2 * H3 * X /* W_ih x */ + 2 * H3 * X /* U x */);
  EXPECT_EQ(f.per_call(3, 25), 3 * (f.per_agent + 25 * f.per_row));
  // docs/performance.md's figure for 25 modes: 28.75 MFLOP per agent.
  EXPECT_NEAR(static_cast<double>(f.per_call(1, 25)) * 1e-6, 28.75, 0.005);
}

TEST(ExecutedFlops, NeverMoreThanTheGraphsAsWritten) {
  for (const char* name : {"eth_vel", "eth_attention_radius_3", "int_ee_me", "robot", "ped_n2k5", "ped_birnn",
                           "veh_robot_dims", "veh_cnn_nodist"}) {
    SCOPED_TRACE(name);
    const auto m = load(name);
    ASSERT_TRUE(m);
    const uint64_t modes = static_cast<uint64_t>(m->hyperparameters.joint_modes());
    for (const AgentModel& a : m->graph().agents) {
      const ModelBudget b = agent_budget(*m, a);
      const ExecutedFlops f = executed_flops(*m, a);
      EXPECT_GT(f.per_row, 0u) << a.node_type;
      EXPECT_LE(f.per_call(1, modes), b.flops_per_agent) << a.node_type;
    }
  }
}

}  // namespace
}  // namespace trajrt
