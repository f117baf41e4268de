#include "scene_file.h"

#include "json_scene_reader.h"

namespace trajrt::data {

bool is_json_scene_path(const std::string& path) {
  static constexpr char kSuffix[] = ".json";
  constexpr size_t n = sizeof kSuffix - 1;
  return path.size() >= n && path.compare(path.size() - n, n, kSuffix) == 0;
}

Result<OwnedScene> read_scene_file(const std::string& path, Derivative derivative, double dt,
                                   const std::vector<StateDim>& state) {
  return is_json_scene_path(path) ? read_json_scene(path) : read_eth_ucy(path, derivative, dt, state);
}

}  // namespace trajrt::data
