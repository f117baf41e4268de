// Scene: what the caller hands the predictor — every tracked agent's states over time.
//
// A Scene only views caller-owned memory (state rows, ids, type names); it
// allocates nothing and the predictor never keeps pointers into it beyond a
// predict() call. Coordinates are world metres in the frame the caller chose;
// predictions come back in the same frame.
//
// State rows follow the model's state layout for the agent's type (see
// `trajrt inspect`): PEDESTRIAN [x, y, vx, vy, ax, ay]; VEHICLE adds heading
// and heading rate. Each agent's rows are contiguous timesteps starting at
// first_timestep (Trajectron++ asserts contiguous tracks too).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace trajrt {

struct AgentTrack {
  std::string_view id;             // unique within the scene
  std::string_view type;           // a node type of the model's environment, e.g. "PEDESTRIAN"
  int first_timestep = 0;          // scene timestep of states[0]
  int num_steps = 0;               // rows in `states`
  const double* states = nullptr;  // num_steps x state_dim, row-major
  int state_dim = 0;               // must equal the type's state layout size
  bool is_robot = false;           // the ego robot (at most one per scene)
};

// A multi-layer raster map (e.g. drivable area, road and lane dividers), uint8
// values 0..255, stored [channels][size_x][size_y] row-major: the first raster
// axis follows world x, the second world y (Trajectron's GeometricMap layout).
// The homography takes world metres to map pixels: pixel = H * [x, y, 1]
// (the third row is ignored, as the original does).
struct SceneMap {
  const uint8_t* data = nullptr;
  int channels = 0;
  int size_x = 0;
  int size_y = 0;
  double homography[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
};

struct Scene {
  double dt = 0;                       // seconds per timestep; must match the model's
  const AgentTrack* agents = nullptr;  // in scene order: this is the neighbour order
  size_t num_agents = 0;
  // The map for agent types whose model encodes one (required for those models).
  const SceneMap* map = nullptr;
  // The robot's future (for models that condition on it) is its own AgentTrack
  // (is_robot = true) extended past t with its planned states up to t + horizon.
};

}  // namespace trajrt
