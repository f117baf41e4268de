// A deterministic synthetic pedestrian scene for benchmarks: N agents on a
// jittered grid 1.6 m apart (so most have neighbours within a 3 m radius),
// walking at ~1.3 m/s with gentle, seeded curvature, `steps` timesteps long.
// States follow `state` (position, velocity, acceleration; [x, y, vx, vy, ax, ay] by
// default) with causal derivatives.
#pragma once

#include <cstdint>
#include <vector>

#include "owned_scene.h"
#include "trajrt/model_graph.h"
#include "trajrt/status.h"

namespace trajrt::data {

OwnedScene synthetic_pedestrian_scene(size_t agents, int steps = 9, double dt = 0.4, uint64_t seed = 1);
// With the rows of a model's pedestrian layout (refused if positions cannot give it).
Result<OwnedScene> synthetic_pedestrian_scene(size_t agents, int steps, double dt, const std::vector<StateDim>& state,
                                              uint64_t seed = 1);

}  // namespace trajrt::data
