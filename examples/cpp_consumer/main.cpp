// cpp_consumer MODEL.trajrt: a few synthetic pedestrians walking, predicted with
// the C++ API of an installed trajrt; prints each agent's most likely path.
// Exit status 0 on success, 1 on any error (message on stderr).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "trajrt/predictor.h"
#include "trajrt/version.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s MODEL.trajrt\n", argv[0]);
    return 1;
  }
  auto model = trajrt::Model::load(argv[1]);
  if (!model.ok()) {
    std::fprintf(stderr, "cpp_consumer: %s\n", model.status().to_string().c_str());
    return 1;
  }
  const double dt = (*model)->environment.dt;
  const int steps = 8;      // history t = 0..7, predicted from t = 7
  const int state_dim = 6;  // PEDESTRIAN: x, y, vx, vy, ax, ay

  // Four pedestrians walking in straight lines at 1-1.5 m/s, two crossing the others.
  struct Walker {
    const char* id;
    double x0, y0, vx, vy;
  };
  const Walker walkers[] = {{"ped-1", 0.0, 0.0, 1.2, 0.0},
                            {"ped-2", 0.0, 1.5, 1.1, 0.1},
                            {"ped-3", 6.0, -3.0, 0.0, 1.0},
                            {"ped-4", 9.0, 1.0, -1.4, 0.0}};
  std::vector<std::vector<double>> states;
  std::vector<trajrt::AgentTrack> agents;
  for (const Walker& w : walkers) {
    std::vector<double> s;
    for (int k = 0; k < steps; ++k)
      s.insert(s.end(), {w.x0 + w.vx * dt * k, w.y0 + w.vy * dt * k, w.vx, w.vy, 0.0, 0.0});
    states.push_back(std::move(s));
  }
  for (size_t i = 0; i < states.size(); ++i)
    agents.push_back({walkers[i].id, "PEDESTRIAN", 0, steps, states[i].data(), state_dim});

  trajrt::PredictorOptions options;
  options.max_agents = 16;
  options.max_neighbors = 16;
  options.max_samples = 0;
  auto predictor = trajrt::Predictor::create(*model, options);
  if (!predictor.ok()) {
    std::fprintf(stderr, "cpp_consumer: %s\n", predictor.status().to_string().c_str());
    return 1;
  }
  trajrt::Prediction out = (*predictor)->make_prediction();
  const trajrt::Scene scene{dt, agents.data(), agents.size()};
  trajrt::PredictRequest request;  // most likely path only
  const trajrt::Status s = (*predictor)->predict(scene, steps - 1, request, out);
  if (!s.ok()) {
    std::fprintf(stderr, "cpp_consumer: %s\n", s.to_string().c_str());
    return 1;
  }
  if (out.num_agents() != agents.size()) {
    std::fprintf(stderr, "cpp_consumer: %zu of %zu agents predicted\n", out.num_agents(), agents.size());
    return 1;
  }
  std::printf("trajrt %s (%s kernels): %zu agents, %d steps of %.2f s\n", TRAJRT_VERSION_STRING,
              (*predictor)->kernel_path(), out.num_agents(), out.horizon(), dt);
  for (size_t a = 0; a < out.num_agents(); ++a) {
    const trajrt::AgentTrack& track = agents[out.agent(a).scene_index];
    const float* path = out.most_likely(a);
    std::printf("%s most likely:", std::string(track.id).c_str());
    for (int k = 0; k < out.horizon(); ++k) {
      if (!std::isfinite(path[2 * k]) || !std::isfinite(path[2 * k + 1])) {
        std::fprintf(stderr, "cpp_consumer: non-finite prediction\n");
        return 1;
      }
      std::printf(" (%.2f, %.2f)", path[2 * k], path[2 * k + 1]);
    }
    std::printf("\n");
  }
  return 0;
}
