#include "agent_runtime.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "trajrt/dcheck.h"
#include "trajrt/scene_inputs.h"

namespace trajrt::detail {

void bind_encoder(AgentRuntime& ar, const GraphDef& g, const Hyperparameters& h) {
  ar.in_history = ar.encoder.input(ValueRole::NodeHistory);
  ar.in_mask = ar.encoder.input(ValueRole::EdgeMask);
  ar.out_condition = ar.encoder.output(ValueRole::Condition);
  ar.out_logits = ar.encoder.output(ValueRole::LatentLogits);
  ar.in_robot_present = ar.encoder.input(ValueRole::RobotPresent);
  ar.in_robot_future = ar.encoder.input(ValueRole::RobotFuture);
  ar.in_map = ar.encoder.input(ValueRole::MapPatch);
  TRAJRT_DCHECK(ar.in_history >= 0 && ar.out_condition >= 0 && ar.out_logits >= 0);
  ar.in_edges.assign(ar.def->edge_types.size(), -1);
  for (int v : g.inputs) {
    const ValueDef& vd = g.values[static_cast<size_t>(v)];
    if (vd.role != ValueRole::EdgeNeighbors) continue;
    TRAJRT_DCHECK(vd.edge_type >= 0 && static_cast<size_t>(vd.edge_type) < ar.in_edges.size());
    ar.in_edges[static_cast<size_t>(vd.edge_type)] = v;
  }
  ar.T = g.values[static_cast<size_t>(ar.in_history)].shape[0];
  ar.D = g.values[static_cast<size_t>(ar.in_history)].shape[1];
  ar.X = static_cast<int>(ar.encoder.size(ar.out_condition));
  ar.K = static_cast<int>(ar.encoder.size(ar.out_logits));
  TRAJRT_DCHECK(ar.K == h.latent_n * h.latent_k && h.joint_modes() >= 1);
  ar.latent_n = h.latent_n;
  ar.latent_k = h.latent_k;
  ar.modes = h.joint_modes();
}

Status bind_decoder(AgentRuntime& ar, const AgentModel& def) {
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
  ar.ds_robot = ds.find_input(ValueRole::RobotStep);
  // The loader's decoder rules (validate_model.cpp, validate_agent): these roles exist.
  TRAJRT_DCHECK(ar.di_x >= 0 && ar.di_state >= 0 && ar.do_h >= 0 && ar.do_a >= 0 && ar.ds_a >= 0 && ar.ds_h >= 0 &&
                ar.so_h >= 0 && ar.so_mus >= 0 && ar.so_log_sigmas >= 0 && ar.so_corrs >= 0);
  ar.P = static_cast<int>(value_floats(di, ar.do_a));
  ar.H = static_cast<int>(value_floats(ds, ar.ds_h));
  if (ar.P != 2 || value_floats(ds, ar.so_mus) != 2 || value_floats(ds, ar.so_log_sigmas) != 2)
    return Status::Unsupported(def.node_type + ": the decoder predicts " + std::to_string(ar.P) +
                               " dims; the dynamics need 2");
  // The loader's role sizes (validate_roles.cpp) and decoder loop sizes (validate_agent).
  TRAJRT_DCHECK(static_cast<int>(value_floats(di, ar.di_state)) == ar.D &&
                static_cast<int>(value_floats(di, ar.di_x)) == ar.X &&
                (ar.ds_x < 0 || static_cast<int>(value_floats(ds, ar.ds_x)) == ar.X) &&
                (ar.di_z < 0 || static_cast<int>(value_floats(di, ar.di_z)) == ar.K) &&
                (ar.ds_z < 0 || static_cast<int>(value_floats(ds, ar.ds_z)) == ar.K) &&
                value_floats(ds, ar.ds_h) == value_floats(di, ar.do_h) &&
                value_floats(ds, ar.so_h) == value_floats(ds, ar.ds_h) && value_floats(ds, ar.ds_a) == 2 &&
                value_floats(ds, ar.so_corrs) == 1);
  return Status::Ok();
}

void bind_initializer(AgentRuntime& ar) {
  ar.ii_x = ar.initializer.input(ValueRole::Condition);
  ar.ii_phi = ar.initializer.input(ValueRole::VelocityHeading);
  ar.io_correction = ar.initializer.output(ValueRole::HeadingCorrection);
  TRAJRT_DCHECK(ar.ii_x >= 0 && ar.ii_phi >= 0 && ar.io_correction >= 0 &&
                ar.initializer.size(ar.ii_x) == static_cast<size_t>(ar.X) && ar.initializer.size(ar.ii_phi) == 1 &&
                ar.initializer.size(ar.io_correction) == 1);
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
