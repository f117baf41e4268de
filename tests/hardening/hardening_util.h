// Helpers for the hardening tests: every output of a Prediction as bytes (for
// bit-for-bit comparisons), and the ETH scene at the golden timestep.
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

#include "trajrt/prediction.h"

namespace trajrt::testing {

// Agents (scene index, type, argmax z), p(z|x), most likely, every mode, every sample,
// and the distributions the request filled, appended as raw bytes.
inline std::vector<uint8_t> output_bytes(const Prediction& out, const PredictRequest& req) {
  std::vector<uint8_t> v;
  auto put = [&v](const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    v.insert(v.end(), b, b + n);
  };
  const size_t n = out.num_agents(), ph = static_cast<size_t>(out.horizon()), k = static_cast<size_t>(out.num_modes());
  put(&n, sizeof n);
  for (size_t a = 0; a < n; ++a) {
    const AgentPrediction& ap = out.agent(a);
    put(&ap.scene_index, sizeof ap.scene_index);
    put(&ap.agent_type, sizeof ap.agent_type);
    put(&ap.most_likely_z, sizeof ap.most_likely_z);
    put(&ap.initial_heading, sizeof ap.initial_heading);
    if (req.most_likely) put(out.most_likely(a), ph * 2 * sizeof(float));
    if (req.all_modes) {
      put(out.pz(a), k * sizeof(float));
      for (size_t z = 0; z < k; ++z) put(out.mode(a, static_cast<int>(z)), ph * 2 * sizeof(float));
    }
    for (int s = 0; s < out.num_samples(); ++s) put(out.sample(a, s), ph * 2 * sizeof(float));
    if (req.most_likely_distribution) put(out.most_likely_distribution(a), ph * sizeof(Gaussian2));
    if (req.full_distribution)
      for (size_t step = 0; step < ph; ++step)
        put(out.full_distribution(a, static_cast<int>(step)), k * sizeof(MixtureComponent));
  }
  return v;
}

// A request that fills everything (seeded samples).
inline PredictRequest full_request(int samples = 20, uint64_t seed = 7) {
  PredictRequest r;
  r.all_modes = true;
  r.most_likely_distribution = true;
  r.full_distribution = true;
  r.num_samples = samples;
  r.seed = seed;
  return r;
}

}  // namespace trajrt::testing
