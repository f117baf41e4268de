// OwnedScene: a Scene together with the memory it views (ids, types, states,
// the map's bytes), for scenes read from files. Move-only, so the views never dangle.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "trajrt/scene.h"

namespace trajrt::data {

// The last timestep a scene file may hold (every reader: JSON scenes, raw ETH/UCY files,
// Trajectron++ pickles). Far beyond any recording, and small enough that a timestep plus a
// track's length stays an int and no per-timestep table of a hostile file is huge.
constexpr int kMaxSceneTimestep = 100'000'000;

struct OwnedAgent {
  std::string id, type;
  int first_timestep = 0;
  int state_dim = 0;
  bool is_robot = false;
  std::vector<double> states;  // [steps][state_dim]
  int last_timestep() const {
    return first_timestep + (state_dim ? static_cast<int>(states.size()) / state_dim : 0) - 1;
  }
};

// One entry of a data set's standardization (a Trajectron++ Environment's
// `standardization[type][quantity][axis]`): the statistics its models were trained with.
struct StateStatistics {
  std::string type, quantity, axis;  // "PEDESTRIAN", "velocity", "x"
  double mean = 0, std = 1;
};

class OwnedScene {
 public:
  OwnedScene() = default;
  OwnedScene(OwnedScene&&) = default;
  OwnedScene& operator=(OwnedScene&&) = default;
  OwnedScene(const OwnedScene&) = delete;
  OwnedScene& operator=(const OwnedScene&) = delete;

  std::string name;
  double dt = 0;
  int timesteps = 0;  // 1 + the last timestep of any agent
  std::vector<OwnedAgent> agents;

  // Optional raster map: when has_map, `map` describes `map_data`
  // ([channels][size_x][size_y] bytes); rebuild_tracks() points map.data at it.
  bool has_map = false;
  std::vector<uint8_t> map_data;
  SceneMap map;
  std::vector<std::string> map_layers;  // optional: one name per map channel, e.g. "drivable area"

  // The data set's standardization when the source records it (a Trajectron++ pickle);
  // empty for raw and JSON files. Checked against the model's (scene_model_check.h).
  std::vector<StateStatistics> statistics;

  // Refreshes the views; call after changing `agents` or the map.
  void rebuild_tracks();
  Scene scene() const { return Scene{dt, tracks_.data(), tracks_.size(), has_map ? &map : nullptr}; }

 private:
  std::vector<AgentTrack> tracks_;
};

}  // namespace trajrt::data
