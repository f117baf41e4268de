#include "golden_file.h"

#include "json_array.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>

namespace trajrt::golden {
namespace {

using nlohmann::json;

}  // namespace

std::vector<AgentTrack> GoldenScene::tracks() const {
  std::vector<AgentTrack> out;
  out.reserve(nodes.size());
  for (const GoldenNode& n : nodes) {
    AgentTrack a;
    a.id = n.id;
    a.type = n.type;
    a.first_timestep = n.first_timestep;
    a.state_dim = n.state_dim;
    a.num_steps = n.state_dim ? static_cast<int>(n.states.size() / static_cast<size_t>(n.state_dim)) : 0;
    a.states = n.states.data();
    a.is_robot = n.is_robot;
    out.push_back(a);
  }
  return out;
}

namespace {

// The bytes of `file`, a path relative to the golden file at `path`.
Status read_beside(const std::string& path, const std::string& file, std::vector<uint8_t>& bytes) {
  const std::string dir = path.find('/') == std::string::npos ? "." : path.substr(0, path.find_last_of('/'));
  std::ifstream raw(dir + "/" + file, std::ios::binary);
  if (!raw) return Status::IoError(path + ": cannot open " + dir + "/" + file);
  bytes.assign(std::istreambuf_iterator<char>(raw), std::istreambuf_iterator<char>());
  return Status::Ok();
}

// A position GMM field {"mus": [PH][2], "cov": [PH][2][2]} of a case, if present.
Status read_gmm(const json& c, const char* key, Array& mus, Array& cov, const std::string& what) {
  if (!c.contains(key) || !c[key].is_object()) return Status::Ok();
  TRAJRT_RETURN_IF_ERROR(flatten_json_array(c[key].value("mus", json()), mus, what + " " + key + ".mus"));
  return flatten_json_array(c[key].value("cov", json()), cov, what + " " + key + ".cov");
}

}  // namespace

Status read_golden_scene(const json& j, const std::string& path, GoldenScene& out) {
  if (!j.contains("scene") || !j["scene"].is_object() || !j["scene"].contains("nodes"))
    return Status::InvalidArgument(path + ": no scene.nodes");
  const json& scene = j["scene"];
  out.dt = scene.value("dt", 0.0);
  for (const json& n : scene["nodes"]) {
    GoldenNode node;
    node.id = n.value("id", "");
    node.type = n.value("type", "");
    node.first_timestep = n.value("first_timestep", 0);
    node.is_robot = n.value("is_robot", false);
    Array states;
    TRAJRT_RETURN_IF_ERROR(flatten_json_array(n.value("states", json::array()), states, "node " + node.id + " states"));
    if (states.shape.size() != 2)
      return Status::InvalidArgument(path + ": node " + node.id + " states are not [steps][dim]");
    node.state_dim = states.shape[1];
    node.states = std::move(states.data);
    out.nodes.push_back(std::move(node));
  }
  // Non-map models' files describe the map but ship no raster (data_file null).
  if (scene.contains("map") && scene["map"].is_object() && scene["map"].value("data_file", json()).is_string()) {
    const json& m = scene["map"];
    Array shape, homography;
    TRAJRT_RETURN_IF_ERROR(flatten_json_array(m.value("shape", json()), shape, "scene.map.shape"));
    TRAJRT_RETURN_IF_ERROR(flatten_json_array(m.value("homography", json()), homography, "scene.map.homography"));
    if (shape.data.size() != 3 || homography.data.size() != 9)
      return Status::InvalidArgument(path + ": scene.map needs a [C, X, Y] shape and a 3x3 homography");
    TRAJRT_RETURN_IF_ERROR(read_beside(path, m.value("data_file", ""), out.map_data));
    const size_t expect = static_cast<size_t>(shape.data[0] * shape.data[1] * shape.data[2]);
    if (out.map_data.size() != expect)
      return Status::InvalidArgument(path + ": map raster has " + std::to_string(out.map_data.size()) +
                                     " bytes, its shape says " + std::to_string(expect));
    out.has_map = true;
    out.map.channels = static_cast<int>(shape.data[0]);
    out.map.size_x = static_cast<int>(shape.data[1]);
    out.map.size_y = static_cast<int>(shape.data[2]);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) out.map.homography[r][c] = homography.data[static_cast<size_t>(r * 3 + c)];
  }
  return Status::Ok();
}

Result<GoldenFile> GoldenFile::load(const std::string& path) {
  try {
    return load_unchecked(path);
  } catch (const std::exception& e) {  // a JSON value of an unexpected type
    return Status::InvalidArgument(path + ": " + e.what());
  }
}

Result<GoldenFile> GoldenFile::load_unchecked(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::IoError("cannot open golden file " + path);
  json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return Status::InvalidArgument(path + ": not a JSON object");
  GoldenFile g;
  g.path = path;
  g.format = j.value("format", "");
  if (g.format != "tpp-golden-1")
    return Status::InvalidArgument(path + ": format '" + g.format + "' is not tpp-golden-1");
  g.model = j.value("model", "");
  g.derivative = j.value("derivative", "");
  TRAJRT_RETURN_IF_ERROR(read_golden_scene(j, path, g));
  if (j.contains("map_patches") && j["map_patches"].is_object() &&
      j["map_patches"].value("data_file", json()).is_string()) {
    std::vector<uint8_t> bytes;
    TRAJRT_RETURN_IF_ERROR(read_beside(path, j["map_patches"].value("data_file", ""), bytes));
    Array shape;
    TRAJRT_RETURN_IF_ERROR(flatten_json_array(j["map_patches"].value("shape", json()), shape, "map_patches.shape"));
    size_t n = 1;
    for (double d : shape.data) n *= static_cast<size_t>(d), g.map_patches.shape.push_back(static_cast<int>(d));
    if (bytes.size() != n * sizeof(float))
      return Status::InvalidArgument(path + ": map patches file size does not match its shape");
    std::vector<float> f(n);
    std::memcpy(f.data(), bytes.data(), bytes.size());
    g.map_patches.data.assign(f.begin(), f.end());
  }
  for (const json& c : j.value("cases", json::array())) {
    GoldenCase gc;
    gc.t = c.value("t", 0);
    gc.node_id = c.value("node_id", "");
    gc.first_history_index = c.value("first_history_index", 0);
    const std::string what = "case t=" + std::to_string(gc.t) + " node " + gc.node_id;
    TRAJRT_RETURN_IF_ERROR(flatten_json_array(c.value("x_st", json()), gc.x_st, what + " x_st"));
    TRAJRT_RETURN_IF_ERROR(flatten_json_array(c.value("x_enc", json()), gc.x_enc, what + " x_enc"));
    TRAJRT_RETURN_IF_ERROR(flatten_json_array(c.value("pz", json()), gc.pz, what + " pz"));
    TRAJRT_RETURN_IF_ERROR(flatten_json_array(c.value("ml", json()), gc.ml, what + " ml"));
    TRAJRT_RETURN_IF_ERROR(flatten_json_array(c.value("modes", json()), gc.modes, what + " modes"));
    TRAJRT_RETURN_IF_ERROR(
        flatten_json_array(c.value("robot_future_st", json()), gc.robot_future_st, what + " robot_future_st"));
    TRAJRT_RETURN_IF_ERROR(
        flatten_json_array(c.value("map_encoding", json()), gc.map_encoding, what + " map_encoding"));
    if (c.contains("map_patch_index") && c["map_patch_index"].is_number_integer())
      gc.map_patch_index = c["map_patch_index"].get<int>();
    TRAJRT_RETURN_IF_ERROR(read_gmm(c, "ml_gmm", gc.ml_gmm_mus, gc.ml_gmm_cov, what));
    TRAJRT_RETURN_IF_ERROR(flatten_json_array(c.value("ml_f64", json()), gc.ml_f64, what + " ml_f64"));
    TRAJRT_RETURN_IF_ERROR(flatten_json_array(c.value("modes_f64", json()), gc.modes_f64, what + " modes_f64"));
    TRAJRT_RETURN_IF_ERROR(read_gmm(c, "ml_gmm_f64", gc.ml_gmm_f64_mus, gc.ml_gmm_f64_cov, what));
    if (c.contains("ml_control_gmm") && c["ml_control_gmm"].is_object()) {
      const json& cg = c["ml_control_gmm"];
      TRAJRT_RETURN_IF_ERROR(
          flatten_json_array(cg.value("mus", json()), gc.ml_control_mus, what + " ml_control_gmm.mus"));
      TRAJRT_RETURN_IF_ERROR(
          flatten_json_array(cg.value("log_sigmas", json()), gc.ml_control_log_sigmas, what + " log_sigmas"));
      TRAJRT_RETURN_IF_ERROR(flatten_json_array(cg.value("corrs", json()), gc.ml_control_corrs, what + " corrs"));
    }
    if (c.contains("edge_scaling_ids"))
      for (const json& id : c["edge_scaling_ids"]) gc.edge_scaling_ids.push_back(id.get<std::string>());
    if (c.contains("neighbors") && c["neighbors"].is_object()) {
      for (auto it = c["neighbors"].begin(); it != c["neighbors"].end(); ++it) {
        GoldenNeighbors nb;
        for (const json& id : it.value().value("ids", json::array())) nb.ids.push_back(id.get<std::string>());
        TRAJRT_RETURN_IF_ERROR(
            flatten_json_array(it.value().value("states_st", json()), nb.states_st, what + " states_st"));
        TRAJRT_RETURN_IF_ERROR(
            flatten_json_array(it.value().value("edge_scaling", json()), nb.edge_scaling, what + " edge_scaling"));
        gc.neighbors[it.key()] = std::move(nb);
      }
    }
    g.cases.push_back(std::move(gc));
  }
  g.map.data = g.map_data.data();  // after the moves above: the vector keeps its buffer
  return g;
}

}  // namespace trajrt::golden
