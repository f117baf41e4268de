// libFuzzer target: the raw ETH/UCY tracker-file reader (read_eth_ucy takes a path,
// so each input is written to a per-process temporary file) with both derivatives.
// A scene that reads is predicted at one timestep by the eth_vel model, so parsed
// hostile scenes (huge coordinates, huge frame numbers, crowds) reach the predictor.
// Seeds: the first lines of the raw test files (tools/fuzz.sh) and fuzz/seeds/eth_ucy.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "eth_ucy_reader.h"
#include "fuzz_common.h"
#include "trajrt/predictor.h"

namespace {
struct State {
  std::string path;
  trajrt::fuzz::ModelRunner ped{"eth_vel", 64, 32};
  State() {
    const char* tmp = std::getenv("TMPDIR");
    path = std::string(tmp && *tmp ? tmp : "/tmp") + "/trajrt_fuzz_eth_ucy." + std::to_string(getpid()) + ".txt";
  }
  ~State() { std::remove(path.c_str()); }
};
State& state() {
  static State s;
  return s;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  State& s = state();
  if (size > (1u << 20)) return 0;
  FILE* f = std::fopen(s.path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  for (auto d : {trajrt::data::Derivative::central, trajrt::data::Derivative::causal}) {
    auto scene = trajrt::data::read_eth_ucy(s.path, d);
    if (!scene.ok()) continue;
    // Predict (most likely) at the last step of the first agent: the central scene
    // with samples, the causal one without.
    const trajrt::Scene view = scene->scene();
    if (view.num_agents == 0) continue;
    trajrt::PredictRequest req;
    req.num_samples = d == trajrt::data::Derivative::central ? 2 : 0;
    const trajrt::AgentTrack& a = view.agents[0];
    (void)s.ped.predictor->predict(view, a.first_timestep + a.num_steps - 1, req, s.ped.out);
  }
  return 0;
}
