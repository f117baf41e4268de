#include "trajectron_pickle_reader.h"

#include <cmath>
#include <fstream>
#include <unordered_map>
#include <unordered_set>

#include "pickle_vm.h"

namespace trajrt::data {
namespace {

using pickle::Global;
using pickle::Kind;
using pickle::Value;

constexpr size_t kMaxHeaderColumns = 64;
constexpr size_t kMaxStatistics = 1024;

// trajrt's pedestrian state, in its order, as (quantity, axis) header columns.
constexpr const char* kStateColumns[6][2] = {{"position", "x"}, {"position", "y"},     {"velocity", "x"},
                                             {"velocity", "y"}, {"acceleration", "x"}, {"acceleration", "y"}};

bool is_object_of(const Value* v, Global g) { return v && v->kind == Kind::object && v->global == g; }

bool as_number(const Value* v, double& out) {
  if (!v) return false;
  if (v->kind == Kind::floating)
    out = v->floating;
  else if (v->kind == Kind::integer)
    out = static_cast<double>(v->integer);
  else
    return false;
  return true;
}

// Walks the environment's object graph along the fields Trajectron++ defines.
// Each scene, node, node data and array is taken once (claim): a pickle can share
// one object among many parents for a few bytes, which must not multiply the work
// or the states copied.
class EnvironmentReader {
 public:
  explicit EnvironmentReader(std::string source) : source_(std::move(source)) {}
  Result<std::vector<OwnedScene>> read(const Value& root);

 private:
  Status error(const std::string& where, const std::string& what) const {
    return Status::InvalidArgument(source_ + ": " + where + ": " + what);
  }
  Status claim(const Value* v, const std::string& where, const char* what);
  Result<OwnedScene> read_scene(const Value& scene, size_t index);
  Status read_statistics(const Value* standardization, std::vector<StateStatistics>& out) const;
  Status read_node(const Value& node, const std::string& where, OwnedAgent& out);
  Result<std::string> type_name(const Value* type, const std::string& where);
  Status read_states(const Value* data, const std::string& where, OwnedAgent& out);
  Status column_indices(const Value* header, size_t columns, const std::string& where, size_t (&index)[6]) const;

  std::string source_;
  std::unordered_set<const Value*> claimed_;
  std::unordered_map<const Value*, std::string> type_names_;
};

Status EnvironmentReader::claim(const Value* v, const std::string& where, const char* what) {
  if (!claimed_.insert(v).second) return error(where, std::string("shares its ") + what + " with another");
  return Status::Ok();
}

Result<std::vector<OwnedScene>> EnvironmentReader::read(const Value& root) {
  if (!is_object_of(&root, Global::environment))
    return error("top level",
                 std::string("is a ") + pickle::kind_name(root.kind) + ", not an environment.environment.Environment");
  const Value* scenes = root.get("scenes");
  if (!scenes || scenes->kind != Kind::list) return error("Environment", "'scenes' is missing or not a list");
  std::vector<StateStatistics> statistics;
  TRAJRT_RETURN_IF_ERROR(read_statistics(root.get("standardization"), statistics));
  std::vector<OwnedScene> out;
  for (size_t i = 0; i < scenes->items.size(); ++i) {
    auto s = read_scene(*scenes->items[i], i);
    if (!s.ok()) return s.status();
    out.push_back(std::move(s).value());
    out.back().statistics = statistics;
  }
  return out;
}

// Environment.standardization: {type: {quantity: {axis: {"mean": m, "std": s}}}}, all keys
// str (process_data.py's dict). Absent or None: no statistics.
Status EnvironmentReader::read_statistics(const Value* standardization, std::vector<StateStatistics>& out) const {
  if (!standardization || standardization->kind == Kind::none) return Status::Ok();
  const Status bad =
      error("Environment", "'standardization' is not a dict {type: {quantity: {axis: {'mean', 'std'}}}}");
  auto is_dict = [](const Value* v) { return v && v->kind == Kind::dict; };
  auto is_str = [](const Value* v) { return v && v->kind == Kind::string; };
  if (!is_dict(standardization)) return bad;
  for (const auto& [type, quantities] : standardization->entries) {
    if (!is_str(type) || !is_dict(quantities)) return bad;
    for (const auto& [quantity, axes] : quantities->entries) {
      if (!is_str(quantity) || !is_dict(axes)) return bad;
      for (const auto& [axis, stats] : axes->entries) {
        StateStatistics st{type->text, quantity->text, is_str(axis) ? axis->text : "", 0, 1};
        if (!is_str(axis) || !is_dict(stats) || !as_number(stats->get("mean"), st.mean) ||
            !as_number(stats->get("std"), st.std))
          return bad;
        // Shared dicts could multiply a few bytes into many entries: a real one has a dozen.
        if (out.size() == kMaxStatistics) return error("Environment", "'standardization' has too many entries");
        out.push_back(std::move(st));
      }
    }
  }
  return Status::Ok();
}

Result<OwnedScene> EnvironmentReader::read_scene(const Value& scene, size_t index) {
  std::string where = "scene " + std::to_string(index);
  if (!is_object_of(&scene, Global::scene)) return error(where, "is not an environment.scene.Scene");
  TRAJRT_RETURN_IF_ERROR(claim(&scene, where, "Scene object"));
  OwnedScene out;
  if (const Value* name = scene.get("name"); name && name->kind == Kind::string) {
    out.name = name->text;
    where += " (" + out.name + ")";
  }
  if (!as_number(scene.get("dt"), out.dt) || !(out.dt > 0) || !std::isfinite(out.dt) || out.dt > 1e6)
    return error(where, "'dt' is missing or not a positive number");
  const Value* map = scene.get("map");
  if (map && map->kind != Kind::none) return error(where, "has a map, which this reader does not take");
  // 'timesteps' only bounds the nodes; a hostile value must not reach the integer
  // conversion in the message below (a double outside long's range is UB).
  double timesteps = 0;
  const bool have_timesteps = as_number(scene.get("timesteps"), timesteps);
  if (have_timesteps && !(timesteps >= 0 && timesteps <= kMaxSceneTimestep + 1.0))
    return error(where, "'timesteps' is not a count in [0, " + std::to_string(kMaxSceneTimestep + 1) + "]");
  const Value* nodes = scene.get("nodes");
  if (!nodes || nodes->kind != Kind::list) return error(where, "'nodes' is missing or not a list");
  for (size_t n = 0; n < nodes->items.size(); ++n) {
    OwnedAgent agent;
    TRAJRT_RETURN_IF_ERROR(read_node(*nodes->items[n], where + ", node " + std::to_string(n), agent));
    if (have_timesteps && agent.last_timestep() >= timesteps)
      return error(where, "node '" + agent.id + "' ends at timestep " + std::to_string(agent.last_timestep()) +
                              ", past the scene's " + std::to_string(static_cast<long>(timesteps)) + " timesteps");
    out.agents.push_back(std::move(agent));
  }
  out.rebuild_tracks();
  return out;
}

Result<std::string> EnvironmentReader::type_name(const Value* type, const std::string& where) {
  if (!is_object_of(type, Global::node_type)) return error(where, "'type' is not an environment.node_type.NodeType");
  auto cached = type_names_.find(type);
  if (cached != type_names_.end()) return cached->second;
  const Value* name = type->get("name");
  if (!name || name->kind != Kind::string) return error(where, "its NodeType has no 'name'");
  return type_names_[type] = name->text;
}

Status EnvironmentReader::read_node(const Value& node, const std::string& where, OwnedAgent& out) {
  if (!is_object_of(&node, Global::node)) return error(where, "is not an environment.node.Node");
  TRAJRT_RETURN_IF_ERROR(claim(&node, where, "Node object"));
  const Value* id = node.get("id");
  if (!id || id->kind != Kind::string) return error(where, "'id' is missing or not a str");
  out.id = id->text;
  const std::string at = where + " ('" + out.id + "')";
  auto type = type_name(node.get("type"), at);
  if (!type.ok()) return type.status();
  if (*type != "PEDESTRIAN")
    return error(at, "is a " + *type +
                         "; this reader takes PEDESTRIAN nodes only (their states are "
                         "(position|velocity|acceleration, x|y))");
  out.type = *type;
  const Value* first = node.get("first_timestep");
  if (!first || first->kind != Kind::integer || first->integer < 0 || first->integer > kMaxSceneTimestep)
    return error(at, "'first_timestep' is missing or not a timestep in [0, " + std::to_string(kMaxSceneTimestep) + "]");
  out.first_timestep = static_cast<int>(first->integer);
  if (const Value* robot = node.get("is_robot"); robot && robot->kind == Kind::boolean) out.is_robot = robot->boolean;
  return read_states(node.get("data"), at, out);
}

Status EnvironmentReader::column_indices(const Value* header, size_t columns, const std::string& where,
                                         size_t (&index)[6]) const {
  if (!header || header->kind != Kind::list || header->items.size() != columns || columns > kMaxHeaderColumns)
    return error(where, "data 'header' is not a list of one (quantity, axis) per column");
  for (size_t s = 0; s < 6; ++s) {
    index[s] = columns;
    for (size_t c = 0; c < columns && index[s] == columns; ++c) {
      const Value* h = header->items[c];
      if (h->kind == Kind::tuple && h->items.size() == 2 && h->items[0]->kind == Kind::string &&
          h->items[1]->kind == Kind::string && h->items[0]->text == kStateColumns[s][0] &&
          h->items[1]->text == kStateColumns[s][1])
        index[s] = c;
    }
    if (index[s] == columns)
      return error(where, std::string("data has no column (") + kStateColumns[s][0] + ", " + kStateColumns[s][1] + ")");
  }
  return Status::Ok();
}

Status EnvironmentReader::read_states(const Value* data, const std::string& where, OwnedAgent& out) {
  if (!is_object_of(data, Global::double_header_array))
    return error(where, "'data' is not an environment.data_structures.DoubleHeaderNumpyArray");
  TRAJRT_RETURN_IF_ERROR(claim(data, where, "DoubleHeaderNumpyArray"));
  const Value* array = data->get("data");
  if (!array || array->kind != Kind::array || !array->array_built || array->array.shape.size() != 2)
    return error(where, "node data is not a 2-D numpy array");
  TRAJRT_RETURN_IF_ERROR(claim(array, where, "numpy array"));
  const pickle::NdArray& a = array->array;
  const size_t rows = a.shape[0], cols = a.shape[1];
  if (rows == 0) return error(where, "node data has no rows");
  // rows is bounded first, so that the sum below cannot overflow.
  if (rows > static_cast<size_t>(kMaxSceneTimestep) ||
      out.first_timestep + static_cast<long>(rows) - 1 > kMaxSceneTimestep)
    return error(where, "node data runs past timestep " + std::to_string(kMaxSceneTimestep));
  size_t index[6];
  TRAJRT_RETURN_IF_ERROR(column_indices(data->get("header"), cols, where, index));
  out.state_dim = 6;
  out.states.resize(rows * 6);
  for (size_t r = 0; r < rows; ++r) {
    for (size_t s = 0; s < 6; ++s) {
      const size_t c = index[s];
      const double v = a.data[a.fortran_order ? c * rows + r : r * cols + c];
      if (!std::isfinite(v))
        return error(where, "non-finite state at row " + std::to_string(r) + " (" + kStateColumns[s][0] + ", " +
                                kStateColumns[s][1] + ")");
      out.states[r * 6 + s] = v;
    }
  }
  return Status::Ok();
}

}  // namespace

Result<std::vector<OwnedScene>> read_trajectron_pickle_bytes(const uint8_t* bytes, size_t size,
                                                             const std::string& source) {
  auto doc = pickle::load_pickle(bytes, size, source);
  if (!doc.ok()) return doc.status();
  return EnvironmentReader(source).read(*doc->root());
}

Result<std::vector<OwnedScene>> read_trajectron_pickle(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return Status::IoError("cannot open " + path);
  const std::streamoff size = in.tellg();
  if (size < 0) return Status::IoError("cannot read " + path);
  if (static_cast<uint64_t>(size) > pickle::kMaxPickleBytes)
    return Status::InvalidArgument(path + ": larger than " + std::to_string(pickle::kMaxPickleBytes) + " bytes");
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  in.seekg(0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size)) return Status::IoError("cannot read " + path);
  return read_trajectron_pickle_bytes(bytes.data(), bytes.size(), path);
}

bool is_trajectron_pickle_path(const std::string& path) {
  return path.size() >= 4 && path.compare(path.size() - 4, 4, ".pkl") == 0;
}

}  // namespace trajrt::data
