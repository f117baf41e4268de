// Reads Trajectron++'s processed data files (`<set>_<split>.pkl`, the `dill` pickle
// of an environment.Environment that experiments/pedestrians/process_data.py
// writes) into trajrt's owned scenes, through the restricted pickle machine of
// pickle_vm.h: no Python, no Trajectron++ code, and a pickle naming any global
// outside that environment's classes is refused by name.
//
// What is taken from the pickle, per Scene (in the environment's order):
//   * name (e.g. "eth_test"; the scenes of one environment may share it), dt;
//   * per Node, in the scene's order: id, type name, first_timestep, is_robot, and
//     the states from node.data (a DoubleHeaderNumpyArray) as process_data.py stored
//     them: the columns named (position|velocity|acceleration, x|y), whatever
//     their order in the header, become trajrt's state [px py vx vy ax ay]. No
//     derivative is recomputed: the pickle's velocities and accelerations are used.
// Supported: PEDESTRIAN nodes with float64 (or int16/int64) data, C or Fortran order,
// little-endian; scenes without a map. Anything else is a clear error (vehicle
// nodes carry heading columns and a map this reader does not take).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "owned_scene.h"
#include "trajrt/status.h"

namespace trajrt::data {

// Every scene of the environment pickled in `path`.
Result<std::vector<OwnedScene>> read_trajectron_pickle(const std::string& path);

// The same from bytes in memory; `source` names them in errors.
Result<std::vector<OwnedScene>> read_trajectron_pickle_bytes(const uint8_t* bytes, size_t size,
                                                             const std::string& source);

// True when `path` names a pickle (ends in .pkl), the file kind read_trajectron_pickle reads.
bool is_trajectron_pickle_path(const std::string& path);

}  // namespace trajrt::data
