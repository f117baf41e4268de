// Scenes and frames from Python objects, copied into C++-owned memory so that
// predict() and step() can run with the GIL released.
#pragma once

#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "owned_scene.h"
#include "trajrt/online_predictor.h"

namespace trajrt::python {

// A scene given as a sequence of agents: each a mapping with keys id, type,
// first_timestep, states ([steps, D] array), is_robot (optional), or a tuple in
// that order. `map` is None or a mapping {data: uint8 [C, X, Y], homography: 3x3}.
data::OwnedScene scene_from_agents(const pybind11::sequence& agents, double dt, const pybind11::object& map);

// A frame of the online predictor, owning its ids, types and state rows.
struct OwnedFrame {
  std::vector<std::string> ids, types;
  std::vector<std::vector<double>> states;
  std::vector<FrameAgent> agents;
  Frame frame() const { return Frame{agents.data(), agents.size()}; }
};

// Each agent a mapping with id, type, and either state (1-D array of the type's
// state size) or x, y (and heading); is_robot optional.
OwnedFrame frame_from_agents(const pybind11::sequence& agents);

}  // namespace trajrt::python
