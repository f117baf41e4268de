#include "fuzz_common.h"

#include <cstdio>

namespace trajrt::fuzz {

std::shared_ptr<const Model> load_model_or_die(const std::string& name) {
  const std::string path = models_dir() + "/" + name + ".trajrt";
  auto m = Model::load(path);
  if (!m.ok()) {
    std::fprintf(stderr, "fuzz: cannot load %s: %s (set TRAJRT_FUZZ_MODELS)\n", path.c_str(),
                 m.status().message().c_str());
    std::abort();
  }
  return *m;
}

ModelRunner::ModelRunner(const char* name, size_t max_agents, size_t max_neighbors) : model(load_model_or_die(name)) {
  PredictorOptions o;
  o.max_agents = max_agents;
  o.max_neighbors = max_neighbors;
  o.max_samples = 2;
  predictor = std::move(Predictor::create(model, o)).value();
  out = predictor->make_prediction();
}

namespace {
data::OwnedAgent walker(std::string id, const std::string& type, size_t state_dim, int first, int steps, double x0,
                        double y0) {
  data::OwnedAgent a;
  a.id = std::move(id);
  a.type = type;
  a.first_timestep = first;
  a.state_dim = static_cast<int>(state_dim);
  for (int t = 0; t < steps; ++t)
    for (size_t d = 0; d < state_dim; ++d) {
      double v = 0;
      if (d == 0)
        v = x0 + 0.5 * t;
      else if (d == 1)
        v = y0 + 0.1 * t;
      else if (d == 2)
        v = 1.25;
      else if (d == 3)
        v = 0.25;
      a.states.push_back(v);
    }
  return a;
}
}  // namespace

data::OwnedScene small_scene(const Model& model, int steps) {
  data::OwnedScene s;
  s.dt = model.environment.dt;
  int n = 0;
  int map_channels = 0;
  for (const AgentModel& am : model.graph().agents) {
    if (am.map_encoder) map_channels = std::max(map_channels, am.map_encoder->map_channels);
    for (int k = 0; k < 3; ++k, ++n)
      s.agents.push_back(walker("a" + std::to_string(n), am.node_type, am.state.size(), 0, steps, 1.0 * n, 0.7 * k));
  }
  if (!model.environment.robot_type.empty()) {
    const NodeTypeDef* rt = model.find_node_type(model.environment.robot_type);
    if (rt) {
      data::OwnedAgent r =
          walker("robot", rt->name, rt->state.size(), 0, steps + model.hyperparameters.prediction_horizon, -2.0, -2.0);
      r.is_robot = true;
      s.agents.push_back(std::move(r));
    }
  }
  if (map_channels > 0 && map_channels <= 64) {
    s.has_map = true;
    s.map.channels = map_channels;
    s.map.size_x = 64;
    s.map.size_y = 64;
    s.map_data.resize(static_cast<size_t>(map_channels) * 64 * 64);
    for (size_t i = 0; i < s.map_data.size(); ++i) s.map_data[i] = static_cast<uint8_t>((i * 37) & 0xff);
    double h[3][3] = {{2, 0, 32}, {0, 2, 32}, {0, 0, 1}};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) s.map.homography[r][c] = h[r][c];
  }
  s.timesteps = steps;
  s.rebuild_tracks();
  return s;
}

void predict_once(const std::shared_ptr<const Model>& model) {
  PredictorOptions o;
  o.max_agents = 16;
  o.max_neighbors = 16;
  o.max_samples = 2;
  o.decoder_tile_rows = 16;
  auto p = Predictor::create(model, o);
  if (!p.ok()) return;
  const int steps = model->hyperparameters.maximum_history_length + 2;
  data::OwnedScene scene = small_scene(*model, steps);
  Prediction out = (*p)->make_prediction();
  PredictRequest req;
  req.all_modes = true;
  req.num_samples = 2;
  (void)(*p)->predict(scene.scene(), steps - 1, req, out);
}

}  // namespace trajrt::fuzz
