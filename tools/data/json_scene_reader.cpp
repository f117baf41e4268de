#include "json_scene_reader.h"

#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace trajrt::data {
namespace {

using nlohmann::json;

// Largest raster side and channel count accepted.
constexpr int64_t kMaxMapSide = 1 << 16;
constexpr int64_t kMaxMapChannels = 64;

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  Status error(const std::string& where, const std::string& what) const {
    return Status::InvalidArgument(source_ + ": " + where + ": " + what);
  }

  static const char* type_name(const json& j) { return j.type_name(); }

  Status only_fields(const json& obj, const std::string& where, std::initializer_list<const char*> known) const {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      bool ok = false;
      for (const char* k : known) ok = ok || it.key() == k;
      if (!ok) return error(where.empty() ? "top level" : where, "unknown field '" + it.key() + "'");
    }
    return {};
  }

  Status field(const json& obj, const std::string& where, const char* key, const json*& out) const {
    auto it = obj.find(key);
    if (it == obj.end()) return error(where.empty() ? "top level" : where, std::string("missing field '") + key + "'");
    out = &*it;
    return {};
  }

  Status finite_number(const json& j, const std::string& where, double& out) const {
    if (!j.is_number()) return error(where, std::string("expected a number, got ") + type_name(j));
    out = j.get<double>();
    if (!std::isfinite(out)) return error(where, "not a finite number");
    return {};
  }

  Status integer(const json& j, const std::string& where, int64_t lo, int64_t hi, int64_t& out) const {
    if (!j.is_number_integer()) return error(where, std::string("expected an integer, got ") + type_name(j));
    if (j.is_number_unsigned() && j.get<uint64_t>() > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()))
      return error(where, "out of range");
    out = j.get<int64_t>();
    if (out < lo || out > hi)
      return error(where, std::to_string(out) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return {};
  }

  Status string(const json& j, const std::string& where, std::string& out) const {
    if (!j.is_string()) return error(where, std::string("expected a string, got ") + type_name(j));
    out = j.get<std::string>();
    if (out.empty()) return error(where, "empty string");
    return {};
  }

  Status agent(const json& j, const std::string& where, OwnedAgent& a) const {
    if (!j.is_object()) return error(where, std::string("expected an object, got ") + type_name(j));
    TRAJRT_RETURN_IF_ERROR(only_fields(j, where, {"id", "type", "first_timestep", "states", "is_robot"}));
    const json* f = nullptr;
    TRAJRT_RETURN_IF_ERROR(field(j, where, "id", f));
    TRAJRT_RETURN_IF_ERROR(string(*f, where + ".id", a.id));
    TRAJRT_RETURN_IF_ERROR(field(j, where, "type", f));
    TRAJRT_RETURN_IF_ERROR(string(*f, where + ".type", a.type));
    TRAJRT_RETURN_IF_ERROR(field(j, where, "first_timestep", f));
    int64_t first = 0;
    TRAJRT_RETURN_IF_ERROR(integer(*f, where + ".first_timestep", 0, kMaxSceneTimestep, first));
    a.first_timestep = static_cast<int>(first);
    if (auto it = j.find("is_robot"); it != j.end()) {
      if (!it->is_boolean())
        return error(where + ".is_robot", std::string("expected a boolean, got ") + type_name(*it));
      a.is_robot = it->get<bool>();
    }
    TRAJRT_RETURN_IF_ERROR(field(j, where, "states", f));
    const std::string sw = where + ".states";
    if (!f->is_array()) return error(sw, std::string("expected an array of state rows, got ") + type_name(*f));
    if (f->empty()) return error(sw, "no state rows");
    if (first + static_cast<int64_t>(f->size()) > kMaxSceneTimestep) return error(sw, "track too long");
    a.states.clear();
    for (size_t r = 0; r < f->size(); ++r) {
      const json& row = (*f)[r];
      const std::string rw = sw + "[" + std::to_string(r) + "]";
      if (!row.is_array()) return error(rw, std::string("expected an array of numbers, got ") + type_name(row));
      if (r == 0) {
        if (row.empty()) return error(rw, "empty state row");
        if (row.size() > 64) return error(rw, std::to_string(row.size()) + " numbers, more than 64");
        a.state_dim = static_cast<int>(row.size());
        a.states.reserve(f->size() * row.size());
      } else if (row.size() != static_cast<size_t>(a.state_dim)) {
        return error(
            rw, std::to_string(row.size()) + " numbers, row 0 has " + std::to_string(a.state_dim) + " (ragged states)");
      }
      for (size_t d = 0; d < row.size(); ++d) {
        double v = 0;
        TRAJRT_RETURN_IF_ERROR(finite_number(row[d], rw + "[" + std::to_string(d) + "]", v));
        a.states.push_back(v);
      }
    }
    return {};
  }

  // map.layers: one non-empty name per channel (for plots; the predictor never reads them).
  Status layer_names(const json& j, size_t channels, std::vector<std::string>& out) const {
    if (!j.is_array()) return error("map.layers", std::string("expected an array of strings, got ") + type_name(j));
    if (j.size() != channels)
      return error("map.layers", std::to_string(j.size()) + " names for " + std::to_string(channels) + " channels");
    out.assign(channels, "");
    for (size_t c = 0; c < channels; ++c)
      TRAJRT_RETURN_IF_ERROR(string(j[c], "map.layers[" + std::to_string(c) + "]", out[c]));
    return {};
  }

  Status map(const json& j, const std::string& base_dir, OwnedScene& scene) const {
    const std::string where = "map";
    if (!j.is_object()) return error(where, std::string("expected an object, got ") + type_name(j));
    TRAJRT_RETURN_IF_ERROR(
        only_fields(j, where, {"homography", "channels", "size_x", "size_y", "data_file", "layers"}));
    const json* f = nullptr;
    TRAJRT_RETURN_IF_ERROR(field(j, where, "homography", f));
    if (!f->is_array() || f->size() != 3) return error("map.homography", "expected a 3x3 array of numbers");
    for (size_t r = 0; r < 3; ++r) {
      const json& row = (*f)[r];
      if (!row.is_array() || row.size() != 3) return error("map.homography", "expected a 3x3 array of numbers");
      for (size_t c = 0; c < 3; ++c)
        TRAJRT_RETURN_IF_ERROR(finite_number(row[c],
                                             "map.homography[" + std::to_string(r) + "][" + std::to_string(c) + "]",
                                             scene.map.homography[r][c]));
    }
    int64_t channels = 0, sx = 0, sy = 0;
    TRAJRT_RETURN_IF_ERROR(field(j, where, "channels", f));
    TRAJRT_RETURN_IF_ERROR(integer(*f, "map.channels", 1, kMaxMapChannels, channels));
    TRAJRT_RETURN_IF_ERROR(field(j, where, "size_x", f));
    TRAJRT_RETURN_IF_ERROR(integer(*f, "map.size_x", 1, kMaxMapSide, sx));
    TRAJRT_RETURN_IF_ERROR(field(j, where, "size_y", f));
    TRAJRT_RETURN_IF_ERROR(integer(*f, "map.size_y", 1, kMaxMapSide, sy));
    const uint64_t bytes = static_cast<uint64_t>(channels) * static_cast<uint64_t>(sx) * static_cast<uint64_t>(sy);
    if (bytes > kMaxJsonSceneBytes)
      return error(
          where, std::to_string(bytes) + " bytes of map, more than the limit of " + std::to_string(kMaxJsonSceneBytes));
    std::string file;
    TRAJRT_RETURN_IF_ERROR(field(j, where, "data_file", f));
    TRAJRT_RETURN_IF_ERROR(string(*f, "map.data_file", file));
    const std::string path = (file[0] == '/' || base_dir.empty()) ? file : base_dir + "/" + file;
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) return Status::NotFound(source_ + ": map.data_file: cannot open '" + path + "'");
    const std::streamoff size = in.tellg();
    if (size < 0) return Status::IoError(source_ + ": map.data_file: cannot read '" + path + "'");
    if (static_cast<uint64_t>(size) != bytes)
      return error("map.data_file", "'" + path + "' has " + std::to_string(size) +
                                        " bytes, channels * size_x * size_y = " + std::to_string(bytes));
    scene.map_data.resize(bytes);
    in.seekg(0);
    in.read(reinterpret_cast<char*>(scene.map_data.data()), static_cast<std::streamsize>(bytes));
    if (!in) return Status::IoError(source_ + ": map.data_file: cannot read '" + path + "'");
    if (auto it = j.find("layers"); it != j.end())
      TRAJRT_RETURN_IF_ERROR(layer_names(*it, static_cast<size_t>(channels), scene.map_layers));
    scene.map.channels = static_cast<int>(channels);
    scene.map.size_x = static_cast<int>(sx);
    scene.map.size_y = static_cast<int>(sy);
    scene.has_map = true;
    return {};
  }

  Status scene(const json& root, const std::string& base_dir, OwnedScene& scene) const {
    if (!root.is_object()) return error("top level", std::string("expected an object, got ") + type_name(root));
    TRAJRT_RETURN_IF_ERROR(only_fields(root, "", {"dt", "agents", "map"}));
    const json* f = nullptr;
    TRAJRT_RETURN_IF_ERROR(field(root, "", "dt", f));
    TRAJRT_RETURN_IF_ERROR(finite_number(*f, "dt", scene.dt));
    if (scene.dt <= 0) return error("dt", "must be positive");
    TRAJRT_RETURN_IF_ERROR(field(root, "", "agents", f));
    if (!f->is_array()) return error("agents", std::string("expected an array, got ") + type_name(*f));
    std::set<std::string> ids;
    scene.agents.resize(f->size());
    for (size_t i = 0; i < f->size(); ++i) {
      const std::string where = "agents[" + std::to_string(i) + "]";
      TRAJRT_RETURN_IF_ERROR(agent((*f)[i], where, scene.agents[i]));
      if (!ids.insert(scene.agents[i].id).second)
        return error(where + ".id", "duplicate id '" + scene.agents[i].id + "'");
    }
    if (auto it = root.find("map"); it != root.end()) TRAJRT_RETURN_IF_ERROR(map(*it, base_dir, scene));
    scene.rebuild_tracks();
    return {};
  }

 private:
  std::string source_;
};

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

Result<OwnedScene> parse_json_scene(std::string_view text, const std::string& base_dir, const std::string& source) {
  try {
    json root;
    try {
      root = json::parse(text.begin(), text.end());
    } catch (const json::exception& e) {  // parse_error, out_of_range (number overflow)
      return Status::InvalidArgument(source + ": not valid JSON: " + e.what());
    }
    OwnedScene scene;
    Reader reader(source);
    TRAJRT_RETURN_IF_ERROR(reader.scene(root, base_dir, scene));
    return scene;
  } catch (const std::bad_alloc&) {
    return Status::CapacityExceeded(source + ": out of memory reading the scene");
  } catch (const std::exception& e) {
    return Status::Internal(source + ": " + e.what());
  }
}

Result<OwnedScene> read_json_scene(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return Status::NotFound("cannot open '" + path + "'");
  const std::streamoff size = in.tellg();
  if (size < 0) return Status::IoError("cannot read '" + path + "'");
  if (static_cast<uint64_t>(size) > kMaxJsonSceneBytes)
    return Status::InvalidArgument(path + ": " + std::to_string(size) + " bytes, more than the limit of " +
                                   std::to_string(kMaxJsonSceneBytes));
  std::string text(static_cast<size_t>(size), '\0');
  in.seekg(0);
  in.read(text.data(), size);
  if (!in) return Status::IoError("cannot read '" + path + "'");
  const size_t slash = path.find_last_of('/');
  const std::string base_dir = slash == std::string::npos ? "." : path.substr(0, slash == 0 ? 1 : slash);
  auto scene = parse_json_scene(text, base_dir, path);
  if (!scene.ok()) return scene.status();
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  if (name.size() > 5 && name.compare(name.size() - 5, 5, ".json") == 0) name.resize(name.size() - 5);
  scene->name = name;
  return scene;
}

std::string scene_to_json(const OwnedScene& scene, const std::string& map_data_file) {
  std::ostringstream os;
  os << "{\"dt\": " << number(scene.dt) << ",\n \"agents\": [";
  for (size_t i = 0; i < scene.agents.size(); ++i) {
    const OwnedAgent& a = scene.agents[i];
    os << (i ? ",\n  " : "\n  ") << "{\"id\": " << json(a.id).dump() << ", \"type\": " << json(a.type).dump()
       << ", \"first_timestep\": " << a.first_timestep;
    if (a.is_robot) os << ", \"is_robot\": true";
    os << ", \"states\": [";
    const size_t dim = static_cast<size_t>(a.state_dim);
    for (size_t r = 0; dim && r < a.states.size() / dim; ++r) {
      os << (r ? ", [" : "[");
      for (size_t d = 0; d < dim; ++d) os << (d ? ", " : "") << number(a.states[r * dim + d]);
      os << "]";
    }
    os << "]}";
  }
  os << "\n ]";
  if (scene.has_map) {
    os << ",\n \"map\": {\"homography\": [";
    for (int r = 0; r < 3; ++r) {
      os << (r ? ", [" : "[");
      for (int c = 0; c < 3; ++c) os << (c ? ", " : "") << number(scene.map.homography[r][c]);
      os << "]";
    }
    os << "], \"channels\": " << scene.map.channels << ", \"size_x\": " << scene.map.size_x
       << ", \"size_y\": " << scene.map.size_y << ", \"data_file\": " << json(map_data_file).dump();
    if (!scene.map_layers.empty()) os << ", \"layers\": " << json(scene.map_layers).dump();
    os << "}";
  }
  os << "\n}\n";
  return os.str();
}

}  // namespace trajrt::data
