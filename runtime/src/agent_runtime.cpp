#include "agent_runtime.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <tuple>

#include "trajrt/scene_inputs.h"

namespace trajrt::detail {

Status bind_decoder(AgentRuntime& ar, const AgentModel& def) {
  auto need = [&](int v, const char* what, const GraphDef& g) -> Status {
    if (v < 0) return Status::CorruptModel("graph '" + g.name + "' has no " + what);
    return Status::Ok();
  };
  const GraphDef& di = def.decoder_initial;
  const GraphDef& ds = def.decoder_step;
  ar.di_z = di.find_input(ValueRole::LatentSample);
  ar.di_x = di.find_input(ValueRole::Condition);
  ar.di_state = di.find_input(ValueRole::NodeCurrentState);
  ar.do_h = di.find_output(ValueRole::DecoderHidden);
  ar.do_a = di.find_output(ValueRole::DecoderAction);
  ar.ds_z = ds.find_input(ValueRole::LatentSample);
  ar.ds_x = ds.find_input(ValueRole::Condition);
  ar.ds_a = ds.find_input(ValueRole::DecoderAction);
  ar.ds_h = ds.find_input(ValueRole::DecoderHidden);
  ar.so_h = ds.find_output(ValueRole::DecoderHidden);
  ar.so_mus = ds.find_output(ValueRole::GmmMus);
  ar.so_log_sigmas = ds.find_output(ValueRole::GmmLogSigmas);
  ar.so_corrs = ds.find_output(ValueRole::GmmCorrs);
  for (auto [v, what, g] : {std::tuple{ar.di_x, "Condition input", &def.decoder_initial},
                            std::tuple{ar.di_state, "NodeCurrentState input", &def.decoder_initial},
                            std::tuple{ar.do_h, "DecoderHidden output", &def.decoder_initial},
                            std::tuple{ar.do_a, "DecoderAction output", &def.decoder_initial},
                            std::tuple{ar.ds_a, "DecoderAction input", &def.decoder_step},
                            std::tuple{ar.ds_h, "DecoderHidden input", &def.decoder_step},
                            std::tuple{ar.so_h, "DecoderHidden output", &def.decoder_step},
                            std::tuple{ar.so_mus, "GmmMus output", &def.decoder_step},
                            std::tuple{ar.so_log_sigmas, "GmmLogSigmas output", &def.decoder_step},
                            std::tuple{ar.so_corrs, "GmmCorrs output", &def.decoder_step}})
    TRAJRT_RETURN_IF_ERROR(need(v, what, *g));
  // The step's z is a copy of the initial graph's, row by row (DecoderRollout::decode).
  if (ar.ds_z >= 0 && ar.di_z < 0)
    return Status::CorruptModel(def.node_type + ": graph '" + ds.name + "' reads a LatentSample input that graph '" +
                                di.name + "' does not have");
  ar.P = static_cast<int>(value_floats(di, ar.do_a));
  ar.H = static_cast<int>(value_floats(ds, ar.ds_h));
  if (ar.P != 2 || value_floats(ds, ar.so_mus) != 2 || value_floats(ds, ar.so_log_sigmas) != 2)
    return Status::Unsupported(def.node_type + ": the decoder predicts " + std::to_string(ar.P) +
                               " dims; the dynamics need 2");
  if (static_cast<int>(value_floats(di, ar.di_state)) != ar.D ||
      (ar.di_x >= 0 && static_cast<int>(value_floats(di, ar.di_x)) != ar.X) ||
      (ar.ds_x >= 0 && static_cast<int>(value_floats(ds, ar.ds_x)) != ar.X) ||
      (ar.di_z >= 0 && static_cast<int>(value_floats(di, ar.di_z)) != ar.K) ||
      (ar.ds_z >= 0 && static_cast<int>(value_floats(ds, ar.ds_z)) != ar.K) ||
      value_floats(ds, ar.ds_h) != value_floats(di, ar.do_h) ||
      value_floats(ds, ar.so_h) != value_floats(ds, ar.ds_h) || value_floats(ds, ar.ds_a) != 2 ||
      value_floats(ds, ar.so_corrs) != 1)
    return Status::CorruptModel(def.node_type + ": decoder graphs disagree with the encoder on value sizes");
  ar.ds_robot = ds.find_input(ValueRole::RobotStep);
  return Status::Ok();
}

void softmax_centered(const float* logits, int n, float* p) {
  float mean = 0.f;
  for (int i = 0; i < n; ++i) mean += logits[i];
  mean /= static_cast<float>(n);
  float m = -std::numeric_limits<float>::infinity();
  for (int i = 0; i < n; ++i) m = std::max(m, logits[i] - mean);
  float total = 0.f;
  for (int i = 0; i < n; ++i) total += (p[i] = std::exp(logits[i] - mean - m));
  for (int i = 0; i < n; ++i) p[i] /= total;
}

int argmax(const float* p, int n) {
  int best = 0;
  for (int i = 1; i < n; ++i)
    if (p[i] > p[best]) best = i;
  return best;
}

Status bind_latents(AgentRuntime& ar, const Hyperparameters& h, const std::string& graph_name) {
  if (ar.K != h.latent_n * h.latent_k || h.joint_modes() < 1)
    return Status::CorruptModel("graph '" + graph_name + "': LatentLogits has " + std::to_string(ar.K) +
                                " values; N * K = " + std::to_string(h.latent_n) + " * " + std::to_string(h.latent_k));
  ar.latent_n = h.latent_n;
  ar.latent_k = h.latent_k;
  ar.modes = h.joint_modes();
  return Status::Ok();
}

int latent_distribution(const float* logits, int n, int k, float* latent_pz, float* joint_pz) {
  int ml = 0;
  for (int i = 0; i < n; ++i) {
    softmax_centered(logits + i * k, k, latent_pz + i * k);
    ml = ml * k + argmax(latent_pz + i * k, k);
  }
  if (n == 1) {
    std::copy(latent_pz, latent_pz + k, joint_pz);
    return ml;
  }
  int modes = 1;
  for (int i = 0; i < n; ++i) modes *= k;
  for (int c = 0; c < modes; ++c) {
    float p = 1.f;
    for (int i = 0; i < n; ++i) p *= latent_pz[i * k + mode_latent_value(c, i, n, k)];
    joint_pz[c] = p;
  }
  return ml;
}

void start_unicycle(AgentRuntime& ar, const Scene& scene, int t) {
  const size_t X = static_cast<size_t>(ar.X);
  for (size_t b = 0; b < ar.count; ++b) {
    const double* cur = SceneInputs::state_at(scene.agents[ar.scene_index[b]], t);
    std::memcpy(ar.initializer.value(ar.ii_x) + b * X, ar.encoder.value(ar.out_condition) + b * X, X * sizeof(float));
    ar.initializer.value(ar.ii_phi)[b] = std::atan2(static_cast<float>(cur[3]), static_cast<float>(cur[2]));
  }
  ar.initializer.run(ar.count, nullptr);
  for (size_t b = 0; b < ar.count; ++b) {
    const double* cur = SceneInputs::state_at(scene.agents[ar.scene_index[b]], t);
    const float p0[2] = {static_cast<float>(cur[0]), static_cast<float>(cur[1])};
    const float v0[2] = {static_cast<float>(cur[2]), static_cast<float>(cur[3])};
    ar.start[b] = unicycle_initial_state(p0, v0, ar.initializer.value(ar.io_correction)[b]);
  }
}

}  // namespace trajrt::detail
