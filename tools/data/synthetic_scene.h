// A deterministic synthetic pedestrian scene for benchmarks: N agents on a
// jittered grid 1.6 m apart (so most have neighbours within a 3 m radius),
// walking at ~1.3 m/s with gentle, seeded curvature, `steps` timesteps long.
// States are [x, y, vx, vy, ax, ay] with causal derivatives.
#pragma once

#include <cstdint>

#include "owned_scene.h"

namespace trajrt::data {

OwnedScene synthetic_pedestrian_scene(size_t agents, int steps = 9, double dt = 0.4, uint64_t seed = 1);

}  // namespace trajrt::data
