// A --data argument of `trajrt predict` / `trajrt plot`: a JSON scene
// (docs/scene_format.md) when the name ends in ".json", a scene of a Trajectron++
// processed environment (trajectron_pickle_reader.h) when it ends in ".pkl", else a
// raw ETH/UCY file.
#pragma once

#include <string>
#include <vector>

#include "eth_ucy_reader.h"
#include "owned_scene.h"
#include "trajrt/status.h"

namespace trajrt::data {

enum class SceneFileKind { raw, json, pickle };

SceneFileKind scene_file_kind(const std::string& path);
bool is_json_scene_path(const std::string& path);

// The JSON scene as written, scene `pickle_scene` of the environment as stored, or the
// raw file's states built with `derivative` at `dt` in the pedestrian state layout `state`
// (data::pedestrian_state of the model; only raw files use `derivative` and `state`).
Result<OwnedScene> read_scene_file(const std::string& path, Derivative derivative, double dt,
                                   const std::vector<StateDim>& state, size_t pickle_scene = 0);

}  // namespace trajrt::data
