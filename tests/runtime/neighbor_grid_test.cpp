// NeighborGrid against the full scan it replaces: on random scenes (clusters, pairs
// at the radius within float32 rounding, cell borders, far and beyond-float positions,
// gaps in the tracks), the neighbour lists, their order, every scaling, the mask and
// the encoder inputs are bit-identical with and without the grid, for a one-type
// (eth_vel) and a two-type, two-radius model (int_ee).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "../graph/test_files.h"
#include "trajrt/neighbor_grid.h"
#include "trajrt/scene_inputs.h"

namespace trajrt {
namespace {

constexpr int kSteps = 12;

struct RandomScene {
  std::vector<std::vector<double>> states;
  std::vector<std::string> ids;
  std::vector<AgentTrack> tracks;

  // `dims` per type index; agents of type 0 and 1 alternate when `two_types`.
  RandomScene(const Model& model, bool two_types, size_t agents, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const auto& types = model.environment.node_types;
    const double r = model.attention_radius(types[0].name, types[0].name);
    states.resize(agents);
    ids.resize(agents);
    for (size_t i = 0; i < agents; ++i) {
      const size_t type = two_types ? i % 2 : 0;
      const size_t dim = types[type].state.size();
      double x = 0, y = 0;
      switch (rng() % 6) {
        case 0:
          x = 20 * u(rng), y = 20 * u(rng);
          break;  // a dense cluster
        case 1:
          x = 1.01 * r * static_cast<double>(rng() % 9), y = 0;
          break;  // on cell borders
        case 2:
          x = 1e6 + 30 * u(rng), y = -1e6 + 30 * u(rng);
          break;  // float32 rounding at 1e6
        case 3:
          x = std::ldexp(1.0, 31 + static_cast<int>(rng() % 90)), y = x;
          break;  // far cells
        case 4:
          x = u(rng) < 0.5 ? 1e300 : 3.4e38, y = 1;
          break;  // beyond float range, float max
        default:  // at the radius (within float32 rounding) of the previous agent
          if (i > 0) {
            const double* prev = &states[i - 1][0];
            x = prev[0] + r * (1 + (static_cast<double>(rng() % 5) - 2) * 6e-8), y = prev[1];
          }
      }
      const int first = static_cast<int>(rng() % 4);
      const int steps = kSteps - first - static_cast<int>(rng() % 3);
      const double vx = u(rng) - 0.5, vy = u(rng) - 0.5;
      for (int s = 0; s < steps; ++s) {
        for (size_t d = 0; d < dim; ++d) states[i].push_back(d == 0 ? x + vx * s : d == 1 ? y + vy * s : 0.1 * u(rng));
      }
      ids[i] = "a" + std::to_string(i);
      AgentTrack t;
      t.id = ids[i];
      t.type = types[type].name;
      t.first_timestep = first;
      t.num_steps = steps;
      t.states = states[i].data();
      t.state_dim = static_cast<int>(dim);
      tracks.push_back(t);
    }
  }
  Scene scene(double dt) const { return Scene{dt, tracks.data(), tracks.size(), nullptr}; }
};

void expect_same_graph(const char* model_name, bool two_types) {
  auto m = Model::load(testing::model_path(model_name));
  ASSERT_TRUE(m.ok()) << m.status();
  const Model& model = **m;
  SceneInputs inputs(model);
  constexpr size_t kAgents = 120;
  PredictorOptions options;
  options.max_agents = kAgents;
  NeighborGrid grid;
  grid.reserve(kAgents, inputs.grid_steps());
  const int T = inputs.history_steps();
  size_t connected = 0;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const RandomScene rs(model, two_types, kAgents, seed);
    const Scene scene = rs.scene(model.environment.dt);
    std::vector<int> type_of(kAgents);
    std::vector<size_t> id_order(kAgents);
    int robot = -1;
    ASSERT_TRUE(inputs.resolve(scene, options, SceneInputs::kWholeScene, type_of.data(), id_order.data(), robot).ok());
    for (int t : {0, 3, kSteps - 1}) {
      inputs.index(scene, t, grid);
      ASSERT_TRUE(grid.indexes(scene, t));
      for (size_t node = 0; node < kAgents; ++node) {
        int agent = -1;
        for (size_t ai = 0; ai < model.graph().agents.size(); ++ai)
          if (model.graph().agents[ai].node_type == rs.tracks[node].type) agent = static_cast<int>(ai);
        const float mask_scan = inputs.edge_mask(scene, type_of.data(), node, t);
        const float mask_grid = inputs.edge_mask(scene, type_of.data(), node, t, &grid);
        EXPECT_EQ(std::memcmp(&mask_scan, &mask_grid, sizeof(float)), 0) << seed << " " << t << " " << node;
        if (agent < 0) continue;
        const size_t edges = model.graph().agents[static_cast<size_t>(agent)].edge_types.size();
        std::vector<std::vector<float>> blocks_scan(edges), blocks_grid(edges), blocks_ref(edges);
        std::vector<float*> ptr_scan(edges), ptr_grid(edges);
        for (size_t e = 0; e < edges; ++e) {
          std::vector<size_t> i_scan(kAgents), i_grid(kAgents);
          std::vector<float> s_scan(kAgents), s_grid(kAgents);
          const size_t n_scan = inputs.neighbors(scene, type_of.data(), node, agent, static_cast<int>(e), t,
                                                 i_scan.data(), s_scan.data(), kAgents);
          const size_t n_grid = inputs.neighbors(scene, type_of.data(), node, agent, static_cast<int>(e), t,
                                                 i_grid.data(), s_grid.data(), kAgents, &grid);
          ASSERT_EQ(n_scan, n_grid) << seed << " " << t << " " << node << " " << e;
          connected += n_scan;
          for (size_t k = 0; k < n_scan; ++k) {
            EXPECT_EQ(i_scan[k], i_grid[k]);
            EXPECT_EQ(std::memcmp(&s_scan[k], &s_grid[k], sizeof(float)), 0);
          }
          const size_t n = static_cast<size_t>(T) *
                           model.graph().agents[static_cast<size_t>(agent)].edge_types[e].neighbor_state_dim;
          blocks_scan[e].assign(n, -1.f), blocks_grid[e].assign(n, -1.f);
          // The reference combine: the scan's neighbours' histories summed in its order.
          blocks_ref[e].assign(n, 0.f);
          std::vector<float> one(n);
          for (size_t k = 0; k < n_scan && SceneInputs::present(rs.tracks[node], t); ++k) {
            inputs.neighbor_history(rs.tracks[node], rs.tracks[i_scan[k]], agent, static_cast<int>(e), t, one.data());
            for (size_t q = 0; q < n; ++q) blocks_ref[e][q] += one[q];
          }
          inputs.finish_neighbor_combine(n_scan, blocks_ref[e].data(), n);
          ptr_scan[e] = blocks_scan[e].data(), ptr_grid[e] = blocks_grid[e].data();
        }
        if (!SceneInputs::present(rs.tracks[node], t)) continue;
        std::vector<float> history(static_cast<size_t>(T) * 8), scratch(static_cast<size_t>(T) * 8);
        float m_scan = 0, m_grid = 0;
        ASSERT_TRUE(inputs
                        .encoder_inputs(scene, type_of.data(), node, agent, t, kAgents, history.data(), ptr_scan.data(),
                                        &m_scan, scratch.data())
                        .ok());
        ASSERT_TRUE(inputs
                        .encoder_inputs(scene, type_of.data(), node, agent, t, kAgents, history.data(), ptr_grid.data(),
                                        &m_grid, scratch.data(), &grid)
                        .ok());
        EXPECT_EQ(std::memcmp(&m_scan, &m_grid, sizeof(float)), 0);
        EXPECT_EQ(std::memcmp(&mask_scan, &m_grid, sizeof(float)), 0);  // the one pass gives edge_mask()'s value
        for (size_t e = 0; e < edges; ++e) {
          EXPECT_EQ(std::memcmp(blocks_scan[e].data(), blocks_grid[e].data(), blocks_scan[e].size() * sizeof(float)), 0)
              << seed << " " << t << " " << node << " " << e;
          EXPECT_EQ(std::memcmp(blocks_ref[e].data(), blocks_grid[e].data(), blocks_ref[e].size() * sizeof(float)), 0)
              << seed << " " << t << " " << node << " " << e;
        }
      }
    }
  }
  EXPECT_GT(connected, 500u);  // the scenes do connect agents (else the comparison says nothing)
}

TEST(NeighborGrid, SameGraphAsTheScanOneType) { expect_same_graph("eth_vel", false); }
TEST(NeighborGrid, SameGraphAsTheScanTwoTypes) { expect_same_graph("int_ee", true); }

TEST(NeighborGrid, ScenesItWasNotBuiltForFallBackToTheScan) {
  auto m = Model::load(testing::model_path("eth_vel"));
  ASSERT_TRUE(m.ok()) << m.status();
  SceneInputs inputs(**m);
  const RandomScene rs(**m, false, 40, 7);
  const Scene scene = rs.scene((*m)->environment.dt);
  NeighborGrid small;
  small.reserve(10, inputs.grid_steps());  // too small for 40 agents: stays unbuilt
  inputs.index(scene, 5, small);
  EXPECT_FALSE(small.indexes(scene, 5));
  EXPECT_EQ(small.candidates(0).count, 0u);
  NeighborGrid grid;
  grid.reserve(40, inputs.grid_steps());
  inputs.index(scene, 5, grid);
  EXPECT_TRUE(grid.indexes(scene, 5));
  EXPECT_FALSE(grid.indexes(scene, 6));  // another t: the neighbour calls scan instead
  std::vector<int> type_of(40, 0);
  for (size_t node = 0; node < 40; ++node)
    for (NeighborGrid* g : {&small, &grid}) {
      const float a = inputs.edge_mask(scene, type_of.data(), node, 6);
      const float b = inputs.edge_mask(scene, type_of.data(), node, 6, g);
      EXPECT_EQ(std::memcmp(&a, &b, sizeof(float)), 0) << node;
    }
}

}  // namespace
}  // namespace trajrt
