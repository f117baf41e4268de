// GoldenFile: a `tpp-golden-1` reference file (outputs of the original
// Trajectron++ on a scene), parsed into a Scene plus per-case expectations.
// The format is documented in ../shared/trajectron/GOLDEN_FORMAT*.md.
//
// JSON null is NaN (history padding). Fields a file lacks stay empty and are
// not compared. Parsing allocates freely: this is a test and CLI tool, not the
// predict path.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "trajrt/scene.h"
#include "trajrt/status.h"

namespace trajrt::golden {

// A nested float array flattened row-major, with its shape.
struct Array {
  std::vector<int> shape;
  std::vector<double> data;
  bool empty() const { return data.empty(); }
};

struct GoldenNeighbors {
  std::vector<std::string> ids;
  Array states_st;     // [n][T][D_nbr]
  Array edge_scaling;  // [n] (nuScenes files: over all connected agents, see edge_scaling_ids)
};

struct GoldenCase {
  int t = 0;
  std::string node_id;
  int first_history_index = 0;
  Array x_st;                                        // [T][D]
  std::map<std::string, GoldenNeighbors> neighbors;  // by edge type name
  std::vector<std::string> edge_scaling_ids;         // nuScenes files
  Array x_enc, pz, ml, modes;                        // [X], [K], [PH][2], [K][PH][2]
  Array robot_future_st;                             // [PH + 1][D_robot] (robot model)
  Array map_encoding;                                // [32] (map models, VEHICLE)
  int map_patch_index = -1;                          // into GoldenFile::map_patches
  Array ml_gmm_mus, ml_gmm_cov;                      // [PH][2], [PH][2][2]
  // Unicycle cases: the same trajectories with the original's unicycle integration in
  // float64 ("Float64 unicycle twins" of GOLDEN_FORMAT_NUS.md); empty for other cases.
  Array ml_f64, modes_f64, ml_gmm_f64_mus, ml_gmm_f64_cov;
  Array ml_control_mus, ml_control_log_sigmas, ml_control_corrs;  // [PH][2], [PH][2], [PH] (nuScenes)
};

struct GoldenNode {
  std::string id, type;
  int first_timestep = 0;
  bool is_robot = false;
  int state_dim = 0;
  std::vector<double> states;  // [steps][state_dim]
};

// What the offline and the online golden formats share: the scene's nodes with their
// states, and the map raster if the file ships one (nuScenes map models).
struct GoldenScene {
  double dt = 0;
  std::vector<GoldenNode> nodes;
  bool has_map = false;
  std::vector<uint8_t> map_data;  // raster bytes beside the JSON file
  SceneMap map;                   // views map_data

  // The Scene of this file: tracks as tracks() returns them, and the map if any.
  Scene scene(const std::vector<AgentTrack>& tracks) const {
    return Scene{dt, tracks.data(), tracks.size(), has_map ? &map : nullptr};
  }
  // Tracks viewing this file's nodes (valid while the file lives, unmodified).
  std::vector<AgentTrack> tracks() const;
};

// Reads j["scene"] of the golden file at `path` into `out` (the map raster from beside
// the file). Set out.map.data = out.map_data.data() once `out` has its final place.
Status read_golden_scene(const nlohmann::json& j, const std::string& path, GoldenScene& out);

struct GoldenFile : GoldenScene {
  std::string path, format, model, derivative;
  std::vector<GoldenCase> cases;
  // A few CNN inputs (before *2-1) the original cropped: [n][C][H][W].
  Array map_patches;

  static Result<GoldenFile> load(const std::string& path);

 private:
  static Result<GoldenFile> load_unchecked(const std::string& path);
};

}  // namespace trajrt::golden
