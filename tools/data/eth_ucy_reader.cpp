#include "eth_ucy_reader.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace trajrt::data {

bool parse_derivative(const std::string& name, Derivative& out) {
  if (name == "central")
    out = Derivative::central;
  else if (name == "causal")
    out = Derivative::causal;
  else
    return false;
  return true;
}

const char* derivative_name(Derivative d) { return d == Derivative::central ? "central" : "causal"; }

void derivative_of(const double* x, size_t n, double dt, Derivative d, double* out) {
  if (n < 2) {
    std::fill(out, out + n, 0.0);
    return;
  }
  if (d == Derivative::central) {
    out[0] = (x[1] - x[0]) / dt;
    for (size_t i = 1; i + 1 < n; ++i) out[i] = (x[i + 1] - x[i - 1]) / (2.0 * dt);
    out[n - 1] = (x[n - 1] - x[n - 2]) / dt;
  } else {
    out[0] = (x[1] - x[0]) / dt;
    for (size_t i = 1; i < n; ++i) out[i] = (x[i] - x[i - 1]) / dt;
  }
}

const std::vector<StateDim>& released_pedestrian_state() {
  static const std::vector<StateDim> layout = {{"position", "x"}, {"position", "y"},     {"velocity", "x"},
                                               {"velocity", "y"}, {"acceleration", "x"}, {"acceleration", "y"}};
  return layout;
}

const std::vector<StateDim>& pedestrian_state(const Model& model) {
  const NodeTypeDef* t = model.find_node_type("PEDESTRIAN");
  return t ? t->state : released_pedestrian_state();
}

namespace {

// The quantities a track's positions give, in the order pedestrian_rows derives them.
enum Column { kPx, kPy, kVx, kVy, kAx, kAy, kColumns };

Status state_columns(const std::vector<StateDim>& state, std::vector<int>& columns) {
  columns.clear();
  for (const StateDim& d : state) {
    const int axis = d.axis == "x" ? 0 : d.axis == "y" ? 1 : -1;
    const int base = d.quantity == "position"       ? kPx
                     : d.quantity == "velocity"     ? kVx
                     : d.quantity == "acceleration" ? kAx
                                                    : -1;
    if (axis < 0 || base < 0)
      return Status::InvalidArgument("the model's pedestrian state names " + d.quantity + "/" + d.axis +
                                     ", which positions alone cannot give");
    columns.push_back(base + axis);
  }
  return Status::Ok();
}

}  // namespace

Status pedestrian_rows(const std::vector<double>& px, const std::vector<double>& py, double dt, Derivative derivative,
                       const std::vector<StateDim>& state, OwnedAgent& agent) {
  std::vector<int> columns;
  TRAJRT_RETURN_IF_ERROR(state_columns(state, columns));
  const size_t n = std::min(px.size(), py.size());
  std::vector<double> q[kColumns];  // per quantity: the track's values
  q[kPx].assign(px.begin(), px.begin() + static_cast<long>(n));
  q[kPy].assign(py.begin(), py.begin() + static_cast<long>(n));
  for (int c = kVx; c < kColumns; ++c) q[c].resize(n);
  derivative_of(q[kPx].data(), n, dt, derivative, q[kVx].data());
  derivative_of(q[kPy].data(), n, dt, derivative, q[kVy].data());
  if (std::any_of(columns.begin(), columns.end(), [](int c) { return c == kAx || c == kAy; })) {
    derivative_of(q[kVx].data(), n, dt, derivative, q[kAx].data());
    derivative_of(q[kVy].data(), n, dt, derivative, q[kAy].data());
  }
  agent.state_dim = static_cast<int>(columns.size());
  agent.states.clear();
  agent.states.reserve(n * columns.size());
  for (size_t i = 0; i < n; ++i)
    for (int c : columns) agent.states.push_back(q[c][i]);
  return Status::Ok();
}

Result<OwnedScene> read_eth_ucy(const std::string& path, Derivative derivative, double dt,
                                const std::vector<StateDim>& state) {
  std::vector<int> columns;
  TRAJRT_RETURN_IF_ERROR(state_columns(state, columns));  // refuse a layout before reading the file
  std::ifstream in(path);
  if (!in) return Status::IoError("cannot open " + path);
  struct Row {
    long frame;
    long track;
    double x, y;
    size_t order;
  };
  std::vector<Row> rows;
  std::string line;
  size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream ls(line);
    double frame, track, x, y;
    if (!(ls >> frame >> track >> x >> y))
      return Status::InvalidArgument(path + ":" + std::to_string(line_no) + ": expected 'frame_id track_id x y'");
    if (!std::isfinite(frame) || !std::isfinite(track) || !std::isfinite(x) || !std::isfinite(y) ||
        std::fabs(frame) > 1e12 || std::fabs(track) > 1e12)
      return Status::InvalidArgument(path + ":" + std::to_string(line_no) + ": non-finite or out-of-range value");
    rows.push_back({static_cast<long>(frame), static_cast<long>(track), x, y, rows.size()});
  }
  if (rows.empty()) return Status::InvalidArgument(path + ": no rows");

  // Timesteps and centring, as process_data.py.
  long min_step = rows[0].frame / 10, max_step = min_step;
  double sx = 0, sy = 0;
  for (const Row& r : rows) {
    min_step = std::min(min_step, r.frame / 10);
    max_step = std::max(max_step, r.frame / 10);
    sx += r.x;
    sy += r.y;
  }
  // Timesteps are ints from here (a track's first one, the scene's count).
  if (max_step - min_step > kMaxSceneTimestep)
    return Status::InvalidArgument(path + ": frames span " + std::to_string(max_step - min_step) +
                                   " steps, more than " + std::to_string(kMaxSceneTimestep));
  const double mx = sx / static_cast<double>(rows.size()), my = sy / static_cast<double>(rows.size());

  std::map<long, std::vector<const Row*>> by_track;
  for (const Row& r : rows) by_track[r.track].push_back(&r);
  struct Track {
    long id;
    long first;
    size_t order;
    std::vector<const Row*> rows;
  };
  std::vector<Track> tracks;
  for (auto& [id, list] : by_track) {
    std::stable_sort(list.begin(), list.end(), [](const Row* a, const Row* b) { return a->frame < b->frame; });
    for (size_t i = 1; i < list.size(); ++i)
      if (list[i]->frame / 10 - list[i - 1]->frame / 10 != 1)
        return Status::InvalidArgument(path + ": track " + std::to_string(id) + " is not contiguous at frame " +
                                       std::to_string(list[i]->frame));
    if (list.size() < 2) continue;  // as process_data.py
    tracks.push_back({id, list[0]->frame / 10 - min_step, list[0]->order, list});
  }
  std::stable_sort(tracks.begin(), tracks.end(), [](const Track& a, const Track& b) {
    return a.first != b.first ? a.first < b.first : a.order < b.order;
  });

  OwnedScene scene;
  scene.dt = dt;
  const std::string file = path.substr(path.find_last_of('/') + 1);
  scene.name = file.substr(0, file.find_last_of('.'));
  std::vector<double> px, py;
  for (const Track& t : tracks) {
    const size_t n = t.rows.size();
    px.resize(n);
    py.resize(n);
    for (size_t i = 0; i < n; ++i) {
      px[i] = t.rows[i]->x - mx;
      py[i] = t.rows[i]->y - my;
    }
    OwnedAgent a;
    a.id = std::to_string(t.id);
    a.type = "PEDESTRIAN";
    a.first_timestep = static_cast<int>(t.first);
    TRAJRT_RETURN_IF_ERROR(pedestrian_rows(px, py, dt, derivative, state, a));
    scene.agents.push_back(std::move(a));
  }
  scene.rebuild_tracks();
  return scene;
}

}  // namespace trajrt::data
