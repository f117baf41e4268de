#include "trajrt/scene_inputs.h"

#include "map_patch.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>

namespace trajrt {
namespace {

int env_type_index(const Model& model, std::string_view name) {
  const auto& types = model.environment.node_types;
  for (size_t i = 0; i < types.size(); ++i)
    if (types[i].name == name) return static_cast<int>(i);
  return -1;
}

// The first agent, in scene order, that repeats the id of an earlier agent of the window
// (num_agents: none). O(N log N): the window's agents sorted by (id, index) into `order`.
template <class InWindow>
size_t first_repeated_id(const Scene& scene, InWindow in_window, size_t* order) {
  size_t n = 0;
  for (size_t i = 0; i < scene.num_agents; ++i)
    if (in_window(scene.agents[i])) order[n++] = i;
  std::sort(order, order + n, [&](size_t a, size_t b) {
    const std::string_view x = scene.agents[a].id, y = scene.agents[b].id;
    return x != y ? x < y : a < b;
  });
  size_t first = scene.num_agents;
  for (size_t k = 1; k < n; ++k)
    if (scene.agents[order[k]].id == scene.agents[order[k - 1]].id) first = std::min(first, order[k]);
  return first;
}

}  // namespace

SceneInputs::SceneInputs(const Model& model) : model_(model) {
  const auto& h = model.hyperparameters;
  max_ht_ = h.maximum_history_length;
  history_steps_ = max_ht_ + 1;
  addition_filter_ = h.edge_addition_filter;
  removal_filter_ = h.edge_removal_filter;
  threshold_ = h.edge_connection_threshold;
  mean_combine_ = h.edge_state_combine == EdgeStateCombine::Mean;

  const auto& types = model.environment.node_types;
  radius_.assign(types.size(), std::vector<float>(types.size(), 0.f));
  for (size_t s = 0; s < types.size(); ++s)
    for (size_t d = 0; d < types.size(); ++d) radius_[s][d] = model.attention_radius(types[s].name, types[d].name);

  for (const AgentModel& agent : model.graph().agents) {
    AgentTables tables;
    tables.node_type = env_type_index(model, agent.node_type);
    const NodeTypeDef& nt = types[static_cast<size_t>(tables.node_type)];
    tables.history_std.assign(nt.std_dev.begin(), nt.std_dev.end());
    const float self_radius = radius_[static_cast<size_t>(tables.node_type)][static_cast<size_t>(tables.node_type)];
    tables.history_std[0] = tables.history_std[1] = self_radius;
    for (const EdgeTypeDef& e : agent.edge_types) {
      AgentTables::Edge edge;
      edge.dst_type = env_type_index(model, e.dst);
      const NodeTypeDef& dst = types[static_cast<size_t>(edge.dst_type)];
      edge.std.assign(dst.std_dev.begin(), dst.std_dev.end());
      edge.std[0] = edge.std[1] = e.attention_radius;
      tables.edges.push_back(std::move(edge));
    }
    const int robot_type = env_type_index(model, model.environment.robot_type);
    if (robot_type >= 0) {
      const NodeTypeDef& rt = types[static_cast<size_t>(robot_type)];
      tables.robot_std.assign(rt.std_dev.begin(), rt.std_dev.end());
      tables.robot_std[0] = tables.robot_std[1] =
          radius_[static_cast<size_t>(tables.node_type)][static_cast<size_t>(robot_type)];
    }
    agents_.push_back(std::move(tables));
  }
  init_grid();
}

void SceneInputs::init_grid() {
  // Adjacency only counts at the steps of the removal filter's non-zero taps.
  for (size_t k = 0; k < removal_filter_.size(); ++k)
    if (removal_filter_[k] != 0.f) grid_offsets_.push_back(static_cast<int>(k));
  float largest = 0.f;  // NaN radii are never adjacent: ignored
  for (const auto& row : radius_)
    for (float r : row)
      if (r > largest) largest = r;
  // 1% wider than the radius: float32 distances may round a little below the exact one
  // (neighbor_grid.h). No positive radius: nothing is adjacent; one cell is simplest.
  grid_cell_ = largest > 0.f ? 1.01 * static_cast<double>(largest) : std::numeric_limits<double>::infinity();
}

void SceneInputs::index(const Scene& scene, int t, NeighborGrid& grid) const {
  grid.build(scene, t, grid_offsets_.data(), grid_offsets_.size(), grid_cell_);
}

template <class Visit>
bool SceneInputs::for_each_candidate(const Scene& scene, NeighborGrid* grid, size_t node, int t, Visit&& visit) const {
  // The grid lists the agents with an adjacency at some counted step; all others scale
  // 0, which only a negative threshold would connect.
  if (grid && threshold_ >= 0.f && grid->indexes(scene, t)) {
    for (size_t j : grid->candidates(node))
      if (!visit(j)) return false;
    return true;
  }
  for (size_t j = 0; j < scene.num_agents; ++j)
    if (!visit(j)) return false;
  return true;
}

Status SceneInputs::resolve(const Scene& scene, const PredictorOptions& options, int t, int* type_of, size_t* id_order,
                            int& robot) const {
  if (scene.num_agents > 0 && scene.agents == nullptr)
    return Status::InvalidArgument("scene has agents but no agent array");
  if (scene.num_agents > options.max_agents)
    return Status::CapacityExceeded(
        "scene has " + std::to_string(scene.num_agents) +
        " agents; the predictor was built for max_agents = " + std::to_string(options.max_agents));
  // A scene.dt other than the model's is not refused: the states are what they are (m, m/s),
  // the model steps at its own dt. It is most likely a mistake, which the front ends say
  // as a warning (tools/data/scene_model_check.h); issue #17 keeps errors for what cannot run.
  // The rows a prediction at t can read: the history window, the edge filters' look-back
  // and the robot future.
  const bool whole = t == kWholeScene;
  if (!whole && (t < -kMaxTimestep || t > kMaxTimestep))
    return Status::InvalidArgument("timestep " + std::to_string(t) + " is out of range (|t| <= 2^28)");
  // |t| <= 2^28 and first_timestep, num_steps are bounded below, so none of this overflows.
  const int lo = whole ? 0 : t - max_ht_ - static_cast<int>(addition_filter_.size() + removal_filter_.size());
  const int hi = whole ? 0 : t + model_.hyperparameters.prediction_horizon;
  auto in_window = [&](const AgentTrack& a) {
    return whole || (a.first_timestep <= hi && a.first_timestep + a.num_steps - 1 >= lo);
  };
  robot = -1;
  const size_t repeated = first_repeated_id(scene, in_window, id_order);
  const auto& types = model_.environment.node_types;
  for (size_t i = 0; i < scene.num_agents; ++i) {
    const AgentTrack& a = scene.agents[i];
    const int type = env_type_index(model_, a.type);
    if (type < 0)
      return Status::InvalidArgument("agent '" + std::string(a.id) + "' has type '" + std::string(a.type) +
                                     "', which the model's environment does not know");
    const size_t dim = types[static_cast<size_t>(type)].state.size();
    if (a.state_dim != static_cast<int>(dim))
      return Status::InvalidArgument("agent '" + std::string(a.id) + "' of type " + std::string(a.type) + " has " +
                                     std::to_string(a.state_dim) + " state dims; the model expects " +
                                     std::to_string(dim));
    if (a.num_steps < 1 || a.states == nullptr)
      return Status::InvalidArgument("agent '" + std::string(a.id) + "' has no states");
    if (a.num_steps > (1 << 24) || a.first_timestep < -kMaxTimestep || a.first_timestep > kMaxTimestep)
      return Status::InvalidArgument("agent '" + std::string(a.id) + "' has an implausible track extent");
    type_of[i] = type;
    if (a.is_robot) {
      if (robot >= 0) return Status::InvalidArgument("scene has more than one robot agent");
      robot = static_cast<int>(i);
    }
    if (!in_window(a)) continue;  // rows this prediction cannot read are not inspected
    const int first = whole ? a.first_timestep : std::max(a.first_timestep, lo);
    const int last = whole ? a.first_timestep + a.num_steps - 1 : std::min(a.first_timestep + a.num_steps - 1, hi);
    for (int s = first; s <= last; ++s) {
      const double* row = state_at(a, s);
      for (size_t d = 0; d < dim; ++d)
        if (!std::isfinite(row[d]))
          return Status::InvalidArgument("agent '" + std::string(a.id) + "' has a non-finite state at timestep " +
                                         std::to_string(s));
    }
    if (i == repeated)
      return Status::InvalidArgument("agent id '" + std::string(a.id) + "' appears twice in the scene");
  }
  return Status::Ok();
}

int SceneInputs::first_history_index(const AgentTrack& a, int t) const {
  return std::max(0, max_ht_ - (t - a.first_timestep));
}

float SceneInputs::adjacency(const AgentTrack& a, const AgentTrack& b, int b_type, float radius, int t) const {
  if (radius <= 0.f || !present(a, t) || !present(b, t)) return 0.f;
  const double* pa = state_at(a, t);
  const double* pb = state_at(b, t);
  // In float32, as the original (its position arrays are float32): a distance of
  // 3.00000000304 m in float64 is 3.0 in float32, inside a 3 m radius (ETH test t = 36).
  const float dx = static_cast<float>(pa[0]) - static_cast<float>(pb[0]);
  const float dy = static_cast<float>(pa[1]) - static_cast<float>(pb[1]);
  // Trajectron multiplies the adjacency by its node-type matrix, whose entries are the
  // neighbour type's enum value (environment index + 1), not 1: an edge to the second
  // node type ramps in twice as fast. The goldens show it; copy it.
  return std::sqrt(dx * dx + dy * dy) <= radius ? static_cast<float>(b_type + 1) : 0.f;
}

float SceneInputs::edge_scaling(const Scene& scene, const int* type_of, size_t node, size_t other, int t) const {
  if (node == other) return 0.f;
  const AgentTrack& a = scene.agents[node];
  const AgentTrack& b = scene.agents[other];
  const float radius = radius_[static_cast<size_t>(type_of[node])][static_cast<size_t>(type_of[other])];
  // new[s] = A[s] * min(1, sum_k f[k] A[s-k]);  result = min(1, sum_k r[k] new[t-k]).
  double result = 0;
  for (size_t k = 0; k < removal_filter_.size(); ++k) {
    const int s = t - static_cast<int>(k);
    if (s < 0 || removal_filter_[k] == 0.f) continue;
    if (adjacency(a, b, type_of[other], radius, s) == 0.f) continue;
    double added = 0;
    for (size_t m = 0; m < addition_filter_.size(); ++m) {
      const int u = s - static_cast<int>(m);
      if (u >= 0) added += static_cast<double>(addition_filter_[m]) * adjacency(a, b, type_of[other], radius, u);
    }
    result += static_cast<double>(removal_filter_[k]) * std::min(1.0, added);
  }
  return static_cast<float>(std::min(1.0, result));
}

void SceneInputs::node_history(const AgentTrack& a, int agent, int t, float* out) const {
  const AgentTables& tab = agents_[static_cast<size_t>(agent)];
  const size_t D = tab.history_std.size();
  const double* cur = state_at(a, t);
  for (int row = 0; row < history_steps_; ++row) {
    const int s = t - max_ht_ + row;
    float* o = out + static_cast<size_t>(row) * D;
    if (!present(a, s)) {
      std::fill(o, o + D, std::numeric_limits<float>::quiet_NaN());
      continue;
    }
    const double* x = state_at(a, s);
    for (size_t d = 0; d < D; ++d) {
      // Trajectron passes mean = [p_t, 0, ...] explicitly: the environment means are not used.
      const double rel = d < 2 ? cur[d] : 0.0;
      o[d] = static_cast<float>((x[d] - rel) / static_cast<double>(tab.history_std[d]));
    }
  }
}

void SceneInputs::neighbor_history(const AgentTrack& node, const AgentTrack& nb, int agent, int edge, int t,
                                   float* out) const {
  const AgentTables::Edge& e = agents_[static_cast<size_t>(agent)].edges[static_cast<size_t>(edge)];
  const size_t Dn = e.std.size();
  const size_t shared = std::min(Dn, static_cast<size_t>(node.state_dim));
  const double* cur = state_at(node, t);
  for (int row = 0; row < history_steps_; ++row) {
    const int s = t - max_ht_ + row;
    const double* x = present(nb, s) ? state_at(nb, s) : nullptr;
    float* o = out + static_cast<size_t>(row) * Dn;
    for (size_t d = 0; d < Dn; ++d) {
      const double value = x ? x[d] : 0.0;  // missing steps are 0.0 in world units
      const double rel = d < shared ? cur[d] : 0.0;
      o[d] = static_cast<float>((value - rel) / static_cast<double>(e.std[d]));
    }
  }
}

size_t SceneInputs::neighbors(const Scene& scene, const int* type_of, size_t node, int agent, int edge, int t,
                              size_t* indices, float* scaling, size_t capacity, NeighborGrid* grid) const {
  const int dst = agents_[static_cast<size_t>(agent)].edges[static_cast<size_t>(edge)].dst_type;
  size_t count = 0;
  for_each_candidate(scene, grid, node, t, [&](size_t j) {
    if (j == node || type_of[j] != dst) return true;
    const float s = edge_scaling(scene, type_of, node, j, t);
    if (s > threshold_) {
      if (count < capacity) {
        indices[count] = j;
        if (scaling) scaling[count] = s;
      }
      ++count;
    }
    return true;
  });
  return count;
}

float SceneInputs::edge_mask(const Scene& scene, const int* type_of, size_t node, int t, NeighborGrid* grid) const {
  double sum = 0;
  size_t count = 0;
  for_each_candidate(scene, grid, node, t, [&](size_t j) {
    const float s = edge_scaling(scene, type_of, node, j, t);
    if (s > threshold_) {
      sum += s;
      ++count;
    }
    return true;
  });
  return mask_of(sum, count);
}

float SceneInputs::mask_of(double sum, size_t count) const {
  // Mean of no neighbour: the original's NaN; trajrt takes the sum rule's 0 (README, "Departures").
  if (mean_combine_ && count > 0) sum /= static_cast<double>(count);
  return static_cast<float>(std::min(1.0, sum));
}

void SceneInputs::finish_neighbor_combine(size_t count, float* combined, size_t n) const {
  if (!mean_combine_ || count == 0) return;  // Sum; no neighbour stays the zero block
  for (size_t k = 0; k < n; ++k) combined[k] /= static_cast<float>(count);
}

Status SceneInputs::encoder_inputs(const Scene& scene, const int* type_of, size_t node, int agent, int t,
                                   size_t max_neighbors, float* history, float* const* edge_neighbors, float* mask,
                                   float* scratch, NeighborGrid* grid) const {
  const AgentTrack& a = scene.agents[node];
  node_history(a, agent, t, history);
  const AgentTables& tab = agents_[static_cast<size_t>(agent)];
  const size_t edges = edge_neighbors ? tab.edges.size() : 0;
  if (edges > kMaxEdgeInputs) return Status::Unsupported("more than 64 edge types");
  size_t count[kMaxEdgeInputs] = {};
  auto floats = [&](size_t e) { return static_cast<size_t>(history_steps_) * tab.edges[e].std.size(); };
  for (size_t e = 0; e < edges; ++e)
    if (float* out = edge_neighbors[e]) std::fill(out, out + floats(e), 0.f);  // no neighbour: a zero block
  // One pass over the candidates in scene order, each one's scaling computed once: every
  // edge type's sum and the mask's add up in the order of the separate scans (neighbors(),
  // edge_mask()), so the values are theirs bit for bit; only the work is shared.
  double mask_sum = 0;
  size_t mask_count = 0, total_neighbors = 0;
  const bool fits = for_each_candidate(scene, grid, node, t, [&](size_t j) {
    const float s = edge_scaling(scene, type_of, node, j, t);
    if (!(s > threshold_)) return true;
    mask_sum += s;
    ++mask_count;
    for (size_t e = 0; e < edges; ++e) {
      float* out = edge_neighbors[e];
      if (out == nullptr || j == node || type_of[j] != tab.edges[e].dst_type) continue;
      if (++total_neighbors > max_neighbors) return false;
      neighbor_history(a, scene.agents[j], agent, static_cast<int>(e), t, scratch);
      const size_t n = floats(e);
      for (size_t k = 0; k < n; ++k) out[k] += scratch[k];
      ++count[e];
    }
    return true;
  });
  if (!fits)
    return Status::CapacityExceeded("agent '" + std::string(a.id) + "' has more than max_neighbors = " +
                                    std::to_string(max_neighbors) + " neighbours at timestep " + std::to_string(t));
  for (size_t e = 0; e < edges; ++e)
    if (float* out = edge_neighbors[e]) finish_neighbor_combine(count[e], out, floats(e));
  if (mask) *mask = mask_of(mask_sum, mask_count);
  return Status::Ok();
}

void SceneInputs::robot_future(const AgentTrack& node, const AgentTrack& robot, int agent, int t, int horizon,
                               float* present_row, float* future) const {
  const std::vector<float>& std_dev = agents_[static_cast<size_t>(agent)].robot_std;
  const size_t Dr = std_dev.size();
  const size_t shared = std::min(Dr, static_cast<size_t>(node.state_dim));
  for (int k = 0; k <= horizon; ++k) {
    float* o = k == 0 ? present_row : future + static_cast<size_t>(k - 1) * Dr;
    const int s = t + k;
    if (!present(robot, s) || !present(node, s)) {
      std::fill(o, o + Dr, 0.f);
      continue;
    }
    const double* r = state_at(robot, s);
    const double* n = state_at(node, s);
    for (size_t d = 0; d < Dr; ++d) {
      const double rel = d < shared ? n[d] : 0.0;
      o[d] = static_cast<float>((r[d] - rel) / static_cast<double>(std_dev[d]));
    }
  }
}

void SceneInputs::map_input(const SceneMap& map, const AgentTrack& node, int agent, int t, float* out) const {
  const AgentModel& am = model_.graph().agents[static_cast<size_t>(agent)];
  const MapEncoderDef& spec = *am.map_encoder;
  const double* cur = state_at(node, t);
  crop_map_patch(map, cur[0], cur[1], cur[spec.heading_state_index], spec, out);
  const size_t n = static_cast<size_t>(map.channels) * static_cast<size_t>(spec.patch_size[1] + spec.patch_size[3]) *
                   static_cast<size_t>(spec.patch_size[0] + spec.patch_size[2]);
  for (size_t i = 0; i < n; ++i) out[i] = out[i] * 2.f - 1.f;
}

}  // namespace trajrt
