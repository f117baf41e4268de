// Role values checked against the environment (internal to graph/).
//
// The scene front end (runtime/src/scene_inputs.cpp) fills the encoder's role inputs
// from the environment: a NodeHistory row has as many floats as the node type's state
// layout, an EdgeNeighbors row as many as the neighbour type's, a robot row as many as
// the robot type's. The executor sizes the same values from their declared shapes. The
// two must agree or the front end writes past a buffer (a row of neighbor_scratch, an
// arena slot), so every role value whose size the environment, the hyperparameters or a
// map encoder spec fixes is compared here, dim by dim, before anything is planned.
//
// Checked: no value of any graph has a zero dim; every node type's state has at least the 2 position dims the front end
// reads (and Unicycle agents the 2 velocity dims after them); NodeHistory is [maximum_history_length + 1, D_node];
// EdgeNeighbors [same T, D_dst] and its edge type's neighbor_state_dim is D_dst; EdgeMask, VelocityHeading and
// HeadingCorrection hold 1 float; RobotPresent and RobotStep D_robot, RobotFuture [prediction_horizon, D_robot] with
// D_robot the environment robot type's; MapPatch [map_channels, patch[1] + patch[3], patch[0] + patch[2]] and the
// heading index inside the state; NodeCurrentState D_node; Condition the encoder's X; LatentSample N * K. Dynamic dims
// are refused for these values. Each error names the graph, the value, its shape and
// the size the environment implies. Types the environment does not know are left to
// validate_model's agent checks.
#pragma once

#include "trajrt/status.h"

namespace trajrt {
namespace fb {
struct Model;
}

Status validate_roles(const fb::Model& model);

}  // namespace trajrt
