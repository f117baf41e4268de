#include "scene_convert.h"

#include <pybind11/numpy.h>

#include <cstring>

#include "errors.h"

namespace py = pybind11;

namespace trajrt::python {
namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Field `key` of a mapping agent, or element `index` of a tuple agent; None when absent.
py::object field(const py::handle& agent, const char* key, size_t index) {
  if (py::isinstance<py::dict>(agent)) {
    py::dict d = py::reinterpret_borrow<py::dict>(agent);
    return d.contains(key) ? py::reinterpret_borrow<py::object>(d[key]) : py::none();
  }
  py::sequence s = py::reinterpret_borrow<py::sequence>(agent);
  return index < s.size() ? py::reinterpret_borrow<py::object>(s[index]) : py::none();
}

std::string where(size_t i, const char* key) { return "agents[" + std::to_string(i) + "]." + key; }

py::object required(const py::handle& agent, const char* key, size_t index, size_t i) {
  py::object v = field(agent, key, index);
  if (v.is_none()) invalid(where(i, key) + ": missing");
  return v;
}

template <typename T>
T cast_field(const py::object& v, size_t i, const char* key) {
  try {
    return v.cast<T>();
  } catch (const py::cast_error&) {
    invalid(where(i, key) + ": wrong type (" + std::string(py::str(py::type::of(v))) + ")");
  }
}

void read_map(const py::object& map, data::OwnedScene& scene) {
  if (map.is_none()) return;
  py::dict d = cast_field<py::dict>(map, 0, "map");
  if (!d.contains("data") || !d.contains("homography")) invalid("map: needs data [C, X, Y] uint8 and homography 3x3");
  auto bytes = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(d["data"]);
  if (!bytes || bytes.ndim() != 3) invalid("map.data: a 3-D uint8 array [channels, size_x, size_y] is needed");
  DoubleArray h = DoubleArray::ensure(d["homography"]);
  if (!h || h.ndim() != 2 || h.shape(0) != 3 || h.shape(1) != 3) invalid("map.homography: a 3x3 array is needed");
  scene.has_map = true;
  scene.map.channels = static_cast<int>(bytes.shape(0));
  scene.map.size_x = static_cast<int>(bytes.shape(1));
  scene.map.size_y = static_cast<int>(bytes.shape(2));
  scene.map_data.assign(bytes.data(), bytes.data() + bytes.size());
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) scene.map.homography[r][c] = h.at(r, c);
}

}  // namespace

data::OwnedScene scene_from_agents(const py::sequence& agents, double dt, const py::object& map) {
  data::OwnedScene scene;
  scene.name = "<numpy>";
  scene.dt = dt;
  scene.agents.reserve(agents.size());
  for (size_t i = 0; i < agents.size(); ++i) {
    const py::handle agent = agents[i];
    data::OwnedAgent a;
    a.id = py::str(required(agent, "id", 0, i));
    a.type = cast_field<std::string>(required(agent, "type", 1, i), i, "type");
    a.first_timestep = cast_field<int>(required(agent, "first_timestep", 2, i), i, "first_timestep");
    DoubleArray states = DoubleArray::ensure(required(agent, "states", 3, i));
    if (!states || states.ndim() != 2 || states.shape(0) < 1)
      invalid(where(i, "states") + ": a 2-D array [steps, state_dim] of numbers with at least one row is needed");
    a.state_dim = static_cast<int>(states.shape(1));
    a.states.assign(states.data(), states.data() + states.size());
    const py::object robot = field(agent, "is_robot", 4);
    a.is_robot = !robot.is_none() && cast_field<bool>(robot, i, "is_robot");
    scene.timesteps = std::max(scene.timesteps, a.last_timestep() + 1);
    scene.agents.push_back(std::move(a));
  }
  read_map(map, scene);
  scene.rebuild_tracks();
  return scene;
}

OwnedFrame frame_from_agents(const py::sequence& agents) {
  OwnedFrame f;
  const size_t n = agents.size();
  f.ids.resize(n);
  f.types.resize(n);
  f.states.resize(n);
  f.agents.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const py::handle agent = agents[i];
    if (!py::isinstance<py::dict>(agent)) invalid("frame[" + std::to_string(i) + "]: a dict is needed");
    f.ids[i] = py::str(required(agent, "id", 0, i));
    f.types[i] = cast_field<std::string>(required(agent, "type", 1, i), i, "type");
    FrameAgent& a = f.agents[i];
    const py::object state = field(agent, "state", 2);
    if (!state.is_none()) {
      DoubleArray row = DoubleArray::ensure(state);
      if (!row || row.ndim() != 1) invalid(where(i, "state") + ": a 1-D array of numbers is needed");
      f.states[i].assign(row.data(), row.data() + row.size());
      a.state = f.states[i].data();
      a.state_dim = static_cast<int>(row.size());
    } else {
      a.x = cast_field<double>(required(agent, "x", 3, i), i, "x");
      a.y = cast_field<double>(required(agent, "y", 4, i), i, "y");
      const py::object heading = field(agent, "heading", 5);
      a.heading = heading.is_none() ? 0.0 : cast_field<double>(heading, i, "heading");
    }
    const py::object robot = field(agent, "is_robot", 6);
    a.is_robot = !robot.is_none() && cast_field<bool>(robot, i, "is_robot");
  }
  // The string views point into f.ids / f.types, which no longer change size.
  for (size_t i = 0; i < n; ++i) {
    f.agents[i].id = f.ids[i];
    f.agents[i].type = f.types[i];
  }
  return f;
}

}  // namespace trajrt::python
