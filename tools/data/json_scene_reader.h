// Reads (and writes) the JSON scene format of docs/scene_format.md:
//
//   {"dt": 0.4,
//    "agents": [{"id": "7", "type": "PEDESTRIAN", "first_timestep": 0,
//                "states": [[x, y, vx, vy, ax, ay], ...], "is_robot": false}, ...],
//    "map": {"homography": [[...], [...], [...]], "channels": C, "size_x": X, "size_y": Y,
//            "data_file": "map.bin"}}                                    (map optional)
//
// Every field is validated; a problem comes back as a Status naming the file and
// the JSON path (e.g. "s.json: agents[3].states[2]: 5 numbers, row 0 has 6"),
// never as an exception or a crash. Unknown fields are refused (typos would
// otherwise be silently ignored). The map's data_file is raw uint8
// [channels][size_x][size_y], relative to the JSON file's folder.
#pragma once

#include <string>
#include <string_view>

#include "owned_scene.h"
#include "trajrt/status.h"

namespace trajrt::data {

// Largest JSON file and map data file read (bytes).
inline constexpr size_t kMaxJsonSceneBytes = size_t{1} << 30;

Result<OwnedScene> read_json_scene(const std::string& path);

// The same from text; `base_dir` resolves a relative map data_file, `source`
// prefixes error messages.
Result<OwnedScene> parse_json_scene(std::string_view text, const std::string& base_dir,
                                    const std::string& source = "<json>");

// The scene as JSON text in the same format (doubles with 17 significant
// digits, so reading it back is exact). With a map, `map_data_file` is written
// as its data_file (the caller writes the bytes there).
std::string scene_to_json(const OwnedScene& scene, const std::string& map_data_file = "");

}  // namespace trajrt::data
