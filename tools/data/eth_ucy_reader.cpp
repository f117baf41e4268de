#include "eth_ucy_reader.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace trajrt::data {

bool parse_derivative(const std::string& name, Derivative& out) {
  if (name == "central") out = Derivative::central;
  else if (name == "causal") out = Derivative::causal;
  else return false;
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

Result<OwnedScene> read_eth_ucy(const std::string& path, Derivative derivative, double dt) {
  std::ifstream in(path);
  if (!in) return Status::IoError("cannot open " + path);
  struct Row { long frame; long track; double x, y; size_t order; };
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
  long min_step = rows[0].frame / 10;
  double sx = 0, sy = 0;
  for (const Row& r : rows) {
    min_step = std::min(min_step, r.frame / 10);
    sx += r.x;
    sy += r.y;
  }
  const double mx = sx / static_cast<double>(rows.size()), my = sy / static_cast<double>(rows.size());

  std::map<long, std::vector<const Row*>> by_track;
  for (const Row& r : rows) by_track[r.track].push_back(&r);
  struct Track { long id; long first; size_t order; std::vector<const Row*> rows; };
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
  std::vector<double> px, py, vx, vy, ax, ay;
  for (const Track& t : tracks) {
    const size_t n = t.rows.size();
    px.resize(n); py.resize(n); vx.resize(n); vy.resize(n); ax.resize(n); ay.resize(n);
    for (size_t i = 0; i < n; ++i) {
      px[i] = t.rows[i]->x - mx;
      py[i] = t.rows[i]->y - my;
    }
    derivative_of(px.data(), n, dt, derivative, vx.data());
    derivative_of(py.data(), n, dt, derivative, vy.data());
    derivative_of(vx.data(), n, dt, derivative, ax.data());
    derivative_of(vy.data(), n, dt, derivative, ay.data());
    OwnedAgent a;
    a.id = std::to_string(t.id);
    a.type = "PEDESTRIAN";
    a.first_timestep = static_cast<int>(t.first);
    a.state_dim = 6;
    a.states.reserve(n * 6);
    for (size_t i = 0; i < n; ++i)
      for (double v : {px[i], py[i], vx[i], vy[i], ax[i], ay[i]}) a.states.push_back(v);
    scene.agents.push_back(std::move(a));
  }
  scene.rebuild_tracks();
  return scene;
}

namespace {

namespace fs = std::filesystem;

std::vector<std::string> tracker_files(const fs::path& dir) {
  std::error_code ec;
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ".txt") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string dataset_name(const fs::path& dir) {
  return dir.filename() == "test" && dir.has_parent_path() ? dir.parent_path().filename().string()
                                                           : dir.filename().string();
}

}  // namespace

std::vector<EthUcyDataset> find_eth_ucy_datasets(const std::string& path, std::string& error) {
  std::error_code ec;
  const fs::path p(path);
  if (fs::is_regular_file(p, ec)) return {{dataset_name(p.parent_path()), {p.string()}}};
  if (!fs::is_directory(p, ec)) {
    error = "no such file or folder: " + path;
    return {};
  }
  if (auto files = tracker_files(p); !files.empty()) return {{dataset_name(p), files}};
  std::vector<EthUcyDataset> out;
  for (const char* d : {"eth", "hotel", "univ", "zara1", "zara2"}) {
    const fs::path test = p / d / "test";
    if (fs::is_directory(test, ec))
      if (auto files = tracker_files(test); !files.empty()) out.push_back({d, files});
  }
  if (out.empty()) error = path + " holds no .txt tracker files nor eth/hotel/univ/zara1/zara2 test folders";
  return out;
}

}  // namespace trajrt::data
