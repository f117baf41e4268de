// ML ADE/FDE of the online modes on streamed ETH/UCY test scenes, next to offline
// (docs/results/online.md):
//   build/bin/online_accuracy MODEL.trajrt RAW_TEST_FILE
// For central and causal inputs: offline = Predictor::predict on the whole scene read with
// that derivative; window / incremental = OnlinePredictor fed every step (central: the
// scene's full states; causal: positions only, derived online). The metric: the argmax-z
// path (`most likely`: decoder mean of the most probable z, GMM mode fed back) against
// the ground truth, at every node-timestep with >= 7 history steps (t - first >= 7) and
// >= 12 future steps; ADE over the 12 steps, FDE at the 12th.
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "eth_ucy_reader.h"
#include "trajrt/online_predictor.h"
#include "trajrt/predictor.h"

using namespace trajrt;

struct Score {
  double ade = 0, fde = 0;
  size_t n = 0;
  void add(const float* path, const AgentTrack& a, int t, int PH) {
    double sum = 0, last = 0;
    for (int k = 1; k <= PH; ++k) {
      const double* gt = a.states + static_cast<size_t>(t + k - a.first_timestep) * static_cast<size_t>(a.state_dim);
      last = std::hypot(path[2 * (k - 1)] - gt[0], path[2 * (k - 1) + 1] - gt[1]);
      sum += last;
    }
    ade += sum / PH, fde += last, ++n;
  }
};

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: online_accuracy MODEL.trajrt RAW_TEST_FILE\n");
    return 2;
  }
  auto model = Model::load(argv[1]);
  if (!model.ok()) return std::fprintf(stderr, "%s\n", model.status().message().c_str()), 2;
  const int PH = (*model)->hyperparameters.prediction_horizon;
  const double dt = static_cast<double>((*model)->environment.dt);
  for (data::Derivative d : {data::Derivative::central, data::Derivative::causal}) {
    auto owned = data::read_eth_ucy(argv[2], d, dt);
    if (!owned.ok()) return std::fprintf(stderr, "%s\n", owned.status().message().c_str()), 2;
    const Scene scene = owned->scene();
    std::map<std::string, size_t> index;
    for (size_t i = 0; i < scene.num_agents; ++i) index[std::string(scene.agents[i].id)] = i;
    auto eligible = [&](const AgentTrack& a, int t) {
      return t - a.first_timestep >= 7 && t + PH < a.first_timestep + a.num_steps;
    };
    PredictRequest request;  // most likely only
    // offline
    PredictorOptions po;
    po.max_agents = scene.num_agents;
    po.max_neighbors = scene.num_agents;
    po.max_samples = 0;
    auto offline = Predictor::create(*model, po);
    if (!offline.ok()) return 2;
    Prediction out = (*offline)->make_prediction();
    Score off;
    int end = 0;
    for (size_t i = 0; i < scene.num_agents; ++i)
      end = std::max(end, scene.agents[i].first_timestep + scene.agents[i].num_steps);
    for (int t = 0; t < end; ++t) {
      if (!(*offline)->predict(scene, t, request, out).ok()) return 3;
      for (size_t a = 0; a < out.num_agents(); ++a) {
        const AgentTrack& tr = scene.agents[out.agent(a).scene_index];
        if (eligible(tr, t)) off.add(out.most_likely(a), tr, t, PH);
      }
    }
    std::printf("%s %-8s offline      ML ADE %.4f FDE %.4f (n = %zu)\n", (*model)->provenance.checkpoint_file.c_str(),
                data::derivative_name(d), off.ade / off.n, off.fde / off.n, off.n);
    for (OnlineEncoder mode : {OnlineEncoder::window, OnlineEncoder::incremental}) {
      OnlineOptions oo;
      oo.encoder = mode;
      oo.max_agents = scene.num_agents;
      oo.max_neighbors = scene.num_agents;
      oo.max_samples = 0;
      OnlinePredictor online(*model, oo);
      if (!online.status().ok()) return 2;
      Prediction o = online.make_prediction();
      Score sc;
      std::vector<FrameAgent> frame;
      for (int t = 0; t < end; ++t) {
        frame.clear();
        for (size_t i = 0; i < scene.num_agents; ++i) {
          const AgentTrack& a = scene.agents[i];
          if (t < a.first_timestep || t >= a.first_timestep + a.num_steps) continue;
          const double* row = a.states + static_cast<size_t>(t - a.first_timestep) * 6;
          FrameAgent f;
          f.id = a.id;
          f.type = a.type;
          if (d == data::Derivative::central)
            f.state = row, f.state_dim = 6;
          else
            f.x = row[0], f.y = row[1];
          frame.push_back(f);
        }
        if (!online.step(t, Frame{frame.data(), frame.size()}).ok()) return 3;
        if (!online.predict(request, o).ok()) return 3;
        for (size_t a = 0; a < o.num_agents(); ++a) {
          const AgentTrack& tr = scene.agents[index[std::string(online.agent_id(o.agent(a).scene_index))]];
          if (eligible(tr, t)) sc.add(o.most_likely(a), tr, t, PH);
        }
      }
      std::printf("%s %-8s %-12s ML ADE %.4f FDE %.4f (n = %zu)\n", (*model)->provenance.checkpoint_file.c_str(),
                  data::derivative_name(d), online_encoder_name(mode), sc.ade / sc.n, sc.fde / sc.n, sc.n);
    }
  }
  return 0;
}
