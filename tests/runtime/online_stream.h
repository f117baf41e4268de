// Frames of a scene for streaming tests: the agents present at t, with their full state
// rows or positions only.
#pragma once

#include <vector>

#include "trajrt/online_predictor.h"
#include "trajrt/scene.h"

namespace trajrt::testing {

inline int scene_end(const Scene& s) {
  int end = 0;
  for (size_t i = 0; i < s.num_agents; ++i) end = std::max(end, s.agents[i].first_timestep + s.agents[i].num_steps);
  return end;
}

// Appends the frame of step t to `out` (cleared first).
inline void frame_at(const Scene& s, int t, bool positions_only, std::vector<FrameAgent>& out) {
  out.clear();
  for (size_t i = 0; i < s.num_agents; ++i) {
    const AgentTrack& a = s.agents[i];
    if (t < a.first_timestep || t >= a.first_timestep + a.num_steps) continue;
    const double* row = a.states + static_cast<size_t>(t - a.first_timestep) * static_cast<size_t>(a.state_dim);
    FrameAgent f;
    f.id = a.id;
    f.type = a.type;
    f.is_robot = a.is_robot;
    if (positions_only) {
      f.x = row[0];
      f.y = row[1];
      if (a.state_dim > 6) f.heading = row[6];
    } else {
      f.state = row;
      f.state_dim = a.state_dim;
    }
    out.push_back(f);
  }
}

}  // namespace trajrt::testing
