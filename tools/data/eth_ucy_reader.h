// Reads a raw ETH/UCY tracker file (`frame_id track_id x y`, whitespace
// separated, metres) into a pedestrian scene the way Trajectron++'s
// experiments/pedestrians/process_data.py does for the test split:
//   * timestep = frame_id // 10, shifted so the first is 0 (dt = 0.4 s);
//   * positions centred on the mean x and mean y over all rows of the file;
//   * tracks with fewer than 2 rows dropped; tracks must be contiguous;
//   * the state rows hold what the model's layout names, in its order (x, y, vx, vy,
//     ax, ay for the released models; x, y, vx, vy for position + velocity ones);
//   * velocity and acceleration per track by the chosen derivative:
//       central: np.gradient (central differences, one-sided at the ends), what
//                the released weights were trained with (it uses x[t+1]);
//       causal:  backward differences [x1-x0, x1-x0, x2-x1, ...] / dt.
// Agent order: by first timestep, ties in file order (the original's pandas
// quicksort order is not reproducible; it only changes neighbour summation order).
#pragma once

#include <string>

#include <vector>

#include "owned_scene.h"
#include "trajrt/model_graph.h"
#include "trajrt/status.h"

namespace trajrt::data {

enum class Derivative { central, causal };

// "central" / "causal" -> Derivative; false for anything else.
bool parse_derivative(const std::string& name, Derivative& out);
const char* derivative_name(Derivative d);

// Derivative of one track's samples x[0..n) with spacing dt into out[0..n).
void derivative_of(const double* x, size_t n, double dt, Derivative d, double* out);

// The pedestrian state layout of the released models: position, velocity, acceleration (x, y each).
const std::vector<StateDim>& released_pedestrian_state();
// The state layout of `model`'s PEDESTRIAN node type (the released one if it has none).
const std::vector<StateDim>& pedestrian_state(const Model& model);

// One pedestrian track's state rows from its positions: the quantities `state` names
// (position, velocity, acceleration; x and y) in its order, velocity and acceleration
// by `derivative`. Sets agent.state_dim and agent.states.
Status pedestrian_rows(const std::vector<double>& px, const std::vector<double>& py, double dt, Derivative derivative,
                       const std::vector<StateDim>& state, OwnedAgent& agent);

// `state`: the layout of the rows to build; only position, velocity and acceleration
// (x, y) can come from a tracker file, anything else is refused.
Result<OwnedScene> read_eth_ucy(const std::string& path, Derivative derivative, double dt = 0.4,
                                const std::vector<StateDim>& state = released_pedestrian_state());

}  // namespace trajrt::data
