#include "scene_file.h"

#include "json_scene_reader.h"
#include "trajectron_pickle_reader.h"

namespace trajrt::data {

bool is_json_scene_path(const std::string& path) {
  static constexpr char kSuffix[] = ".json";
  constexpr size_t n = sizeof kSuffix - 1;
  return path.size() >= n && path.compare(path.size() - n, n, kSuffix) == 0;
}

SceneFileKind scene_file_kind(const std::string& path) {
  if (is_trajectron_pickle_path(path)) return SceneFileKind::pickle;
  return is_json_scene_path(path) ? SceneFileKind::json : SceneFileKind::raw;
}

Result<OwnedScene> read_scene_file(const std::string& path, Derivative derivative, double dt,
                                   const std::vector<StateDim>& state, size_t pickle_scene) {
  switch (scene_file_kind(path)) {
    case SceneFileKind::json:
      return read_json_scene(path);
    case SceneFileKind::raw:
      return read_eth_ucy(path, derivative, dt, state);
    case SceneFileKind::pickle:
      break;
  }
  auto scenes = read_trajectron_pickle(path);
  if (!scenes.ok()) return scenes.status();
  if (pickle_scene >= scenes->size())
    return Status::InvalidArgument(path + " holds " + std::to_string(scenes->size()) + " scenes; scene " +
                                   std::to_string(pickle_scene) + " is not one of them");
  return std::move((*scenes)[pickle_scene]);
}

}  // namespace trajrt::data
