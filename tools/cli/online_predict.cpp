#include "online_predict.h"

#include <algorithm>
#include <vector>

namespace trajrt::cli {

Status stream_and_predict(const std::shared_ptr<const Model>& model, const Scene& scene, int t, OnlineEncoder mode,
                          bool positions_only, Precision precision, const PredictRequest& request,
                          std::unique_ptr<OnlinePredictor>& online, Prediction& out) {
  OnlineOptions options;
  options.encoder = mode;
  options.precision = precision;
  options.max_agents = std::max<size_t>(scene.num_agents, 1);
  options.max_neighbors = options.max_agents;
  options.max_samples = std::max(request.num_samples, 0);
  size_t longest_id = 1;
  for (size_t i = 0; i < scene.num_agents; ++i) longest_id = std::max(longest_id, scene.agents[i].id.size());
  options.max_id_length = longest_id;
  auto created = OnlinePredictor::create(model, options);
  if (!created.ok()) return created.status();
  online = std::move(*created);
  online->set_map(scene.map);
  out = online->make_prediction();
  int first = t;
  for (size_t i = 0; i < scene.num_agents; ++i) first = std::min(first, scene.agents[i].first_timestep);
  std::vector<FrameAgent> frame;
  for (int step = std::max(first, 0); step <= t; ++step) {
    frame.clear();
    for (size_t i = 0; i < scene.num_agents; ++i) {
      const AgentTrack& a = scene.agents[i];
      if (step < a.first_timestep || step >= a.first_timestep + a.num_steps) continue;
      const double* row = a.states + static_cast<size_t>(step - a.first_timestep) * static_cast<size_t>(a.state_dim);
      FrameAgent f;
      f.id = a.id;
      f.type = a.type;
      f.is_robot = a.is_robot;
      if (positions_only) {
        f.x = row[0];
        f.y = row[1];
        const NodeTypeDef* nt = model->find_node_type(a.type);
        for (size_t d = 0; nt && d < nt->state.size(); ++d)
          if (nt->state[d].quantity == "heading" && nt->state[d].axis == "°") f.heading = row[d];
      } else {
        f.state = row;
        f.state_dim = a.state_dim;
      }
      frame.push_back(f);
    }
    TRAJRT_RETURN_IF_ERROR(
        online->step(step, Frame{frame.data(), frame.size()}).with_context("step " + std::to_string(step)));
  }
  return online->predict(request, out);
}

}  // namespace trajrt::cli
