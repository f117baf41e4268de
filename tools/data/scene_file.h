// A --data argument of `trajrt predict` / `trajrt plot`: a JSON scene
// (docs/scene_format.md) when the name ends in ".json", else a raw ETH/UCY file.
#pragma once

#include <string>
#include <vector>

#include "eth_ucy_reader.h"
#include "owned_scene.h"
#include "trajrt/status.h"

namespace trajrt::data {

bool is_json_scene_path(const std::string& path);

// The JSON scene as written, or the raw file's states built with `derivative` at `dt` in
// the pedestrian state layout `state` (data::pedestrian_state of the model).
Result<OwnedScene> read_scene_file(const std::string& path, Derivative derivative, double dt,
                                   const std::vector<StateDim>& state);

}  // namespace trajrt::data
