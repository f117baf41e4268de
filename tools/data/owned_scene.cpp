#include "owned_scene.h"

#include <algorithm>

namespace trajrt::data {

void OwnedScene::rebuild_tracks() {
  tracks_.clear();
  timesteps = 0;
  for (const OwnedAgent& a : agents) {
    AgentTrack t;
    t.id = a.id;
    t.type = a.type;
    t.first_timestep = a.first_timestep;
    t.state_dim = a.state_dim;
    t.num_steps = a.state_dim ? static_cast<int>(a.states.size()) / a.state_dim : 0;
    t.states = a.states.data();
    t.is_robot = a.is_robot;
    tracks_.push_back(t);
    timesteps = std::max(timesteps, a.last_timestep() + 1);
  }
  map.data = has_map ? map_data.data() : nullptr;
}

}  // namespace trajrt::data
