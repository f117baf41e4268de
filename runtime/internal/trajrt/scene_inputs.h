// SceneInputs: the scene front end — from raw agent states to the standardized
// tensors an agent type's encoder graph reads, exactly as Trajectron++'s
// get_node_timestep_data builds them (see ../shared/docs/semantics.md):
//
//  * node history [T = max_ht + 1, D]: (x - [p_t, 0, ...]) / std with the
//    position std replaced by the (type, type) attention radius; rows before
//    first_history_index = max(0, max_ht - (t - first_timestep)) are NaN;
//  * neighbours of edge type src->dst: agents of type dst whose edge scaling
//    at t is above the threshold, in scene order; each standardized relative to
//    the node's full current state on shared dims, missing steps filled with 0.0
//    in world units before standardizing; summed, or averaged for the state
//    combine Mean (no neighbour: a zero block either way);
//  * edge scaling: A[t] * min(1, conv(A, addition filter)[t]) then the removal
//    filter, A[t] = both present and distance <= radius(src, dst), valued as the
//    original's node-type matrix: the neighbour type's enum value (index + 1);
//  * dynamic-edge mask: min(1, sum of the scaling of all neighbours of all types),
//    or min(1, mean of it) for Mean, which is 0 without neighbours (the original's
//    NaN there is trajrt's one deliberate departure).
//
// Neighbour search: with a NeighborGrid built for the scene and t (index()), the
// neighbour, mask and encoder-input calls visit only the grid's candidates
// (neighbor_grid.h), in scene order, with the same exact scaling: the same results as
// without a grid (grid = nullptr: every agent of the scene, O(N) per node), at a
// cost linear in the scene instead of quadratic.
//
// Built once per predictor (allocates its small tables then); every call
// after that only writes into caller-provided buffers (and the grid's own).
#pragma once

#include <cstddef>
#include <vector>

#include "trajrt/model_graph.h"
#include "trajrt/neighbor_grid.h"
#include "trajrt/predictor.h"
#include "trajrt/scene.h"
#include "trajrt/status.h"

namespace trajrt {

class SceneInputs {
 public:
  explicit SceneInputs(const Model& model);

  // Checks the scene against the model and the options, and resolves each
  // agent's node type (index into environment.node_types) into `type_of`
  // (capacity >= options.max_agents); `id_order` is scratch of as many indices (the id
  // check sorts the ids). Returns the robot's index or -1 in `robot`.
  // States (finite) and ids (unique) are checked for the agents and rows a
  // prediction at t can read; t = kWholeScene checks every row of every agent.
  static constexpr int kWholeScene = -2147483647;
  // Timesteps and first timesteps beyond +-2^28 are refused (keeps window arithmetic in int).
  static constexpr int kMaxTimestep = 1 << 28;
  Status resolve(const Scene& scene, const PredictorOptions& options, int t, int* type_of, size_t* id_order,
                 int& robot) const;

  // True when agent a has a state at timestep t.
  static bool present(const AgentTrack& a, int t) {
    return t >= a.first_timestep && t < a.first_timestep + a.num_steps;
  }
  static const double* state_at(const AgentTrack& a, int t) {
    return a.states + static_cast<size_t>(t - a.first_timestep) * static_cast<size_t>(a.state_dim);
  }

  int history_steps() const { return history_steps_; }  // T = max_ht + 1
  int first_history_index(const AgentTrack& a, int t) const;

  // Edge scaling of the edge node->other at t (0 when not connected).
  float edge_scaling(const Scene& scene, const int* type_of, size_t node, size_t other, int t) const;

  // Timesteps a NeighborGrid for this model indexes (NeighborGrid::reserve's max_steps).
  size_t grid_steps() const { return grid_offsets_.size(); }
  // Indexes `scene` at t into `grid` for the neighbour calls below.
  void index(const Scene& scene, int t, NeighborGrid& grid) const;

  // Standardized node history [T, D] into `out`.
  void node_history(const AgentTrack& a, int node_type, int t, float* out) const;

  // Neighbour `nb` of `node` standardized for edge type `edge` of agent graph `agent`:
  // [T, D_nbr] into `out`.
  void neighbor_history(const AgentTrack& node, const AgentTrack& nb, int agent, int edge, int t, float* out) const;

  // Fills every encoder input of `node` (agent graph `agent`) at t:
  // node_history [T, D], edge_neighbors[e] [T, D_nbr(e)] (combined), and the mask.
  // `scratch` holds T * max neighbour dim floats. Fails when the node has more than
  // max_neighbors neighbours.
  Status encoder_inputs(const Scene& scene, const int* type_of, size_t node, int agent, int t, size_t max_neighbors,
                        float* history, float* const* edge_neighbors, float* mask, float* scratch,
                        NeighborGrid* grid = nullptr) const;

  // Connected neighbours of `node` of edge type `edge` (scene indices, in scene order)
  // and their scaling; returns the count (at most `capacity` written).
  size_t neighbors(const Scene& scene, const int* type_of, size_t node, int agent, int edge, int t, size_t* indices,
                   float* scaling, size_t capacity, NeighborGrid* grid = nullptr) const;

  // Dynamic-edge mask of `node`: min(1, sum (Mean: mean) of the scaling of all connected agents).
  float edge_mask(const Scene& scene, const int* type_of, size_t node, int t, NeighborGrid* grid = nullptr) const;

  // Turns `combined` [n], the sum of `count` neighbours' standardized states, into the
  // model's combine: unchanged for Sum, divided by count for Mean (0 neighbours: zeros).
  void finish_neighbor_combine(size_t count, float* combined, size_t n) const;

  // The robot's states at t..t+horizon relative to the node's own states at the same
  // steps (shared dims), standardized with the robot type's std (position std =
  // radius(node type, robot type)); a step where either is absent is all zeros (the
  // original's NaN -> 0). Row 0 into `present_row` [D_r], rows 1..horizon into `future`.
  void robot_future(const AgentTrack& node, const AgentTrack& robot, int agent, int t, int horizon, float* present_row,
                    float* future) const;

  // The map CNN's input for `node` at t: the rotated crop (map_patch.h) as patch * 2 - 1,
  // [channels][H][W] into `out`.
  void map_input(const SceneMap& map, const AgentTrack& node, int agent, int t, float* out) const;

 private:
  struct AgentTables {
    int node_type = -1;              // environment index of the agent type
    std::vector<float> history_std;  // D, position std = radius(type, type)
    struct Edge {
      int dst_type = -1;
      std::vector<float> std;  // D_nbr, position std = radius(edge)
    };
    std::vector<Edge> edges;
    std::vector<float> robot_std;  // D_robot, position std = radius(type, robot type)
  };
  void init_grid();
  float mask_of(double sum, size_t count) const;  // the mask from the connected agents' scaling
  static constexpr size_t kMaxEdgeInputs = 64;    // edge types encoder_inputs() combines
  float adjacency(const AgentTrack& a, const AgentTrack& b, int b_type, float radius, int t) const;
  // Calls visit(j) for the agents that may be connected to `node` at t, ascending: the
  // grid's candidates when it indexes this scene at t, else all; stops when visit is false.
  template <class Visit>
  bool for_each_candidate(const Scene& scene, NeighborGrid* grid, size_t node, int t, Visit&& visit) const;

  const Model& model_;
  int history_steps_ = 0;
  int max_ht_ = 0;
  std::vector<float> addition_filter_, removal_filter_;
  float threshold_ = 0.01f;
  bool mean_combine_ = false;               // edge_state_combine Mean (else Sum; the loader refuses Max)
  std::vector<std::vector<float>> radius_;  // [src type][dst type], 0 = no edge
  std::vector<AgentTables> agents_;         // per Model::agents
  std::vector<int> grid_offsets_;           // t - step of each removal-filter tap != 0 (the steps adjacency counts at)
  double grid_cell_ = 0;                    // NeighborGrid cell width: 1.01 x the largest radius (inf: one cell)
};

}  // namespace trajrt
