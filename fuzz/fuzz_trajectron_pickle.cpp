// libFuzzer target: the restricted reader of Trajectron++'s processed environments
// (read_trajectron_pickle_bytes, tools/data/trajectron_pickle_reader.h) and the pickle
// machine under it. An environment that reads has its first scene predicted at one
// timestep by the eth_vel model (with samples), so hostile states reach the predictor.
// Seeds (fuzz/make_seeds.py): the five processed test environments cut to 4 nodes a
// scene and pickled again, and the first 4 KiB of eth_test.pkl.
#include <cstddef>
#include <cstdint>

#include "fuzz_common.h"
#include "trajectron_pickle_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static trajrt::fuzz::ModelRunner s("eth_vel", 64, 32);
  auto scenes = trajrt::data::read_trajectron_pickle_bytes(data, size, "fuzz.pkl");
  if (!scenes.ok() || scenes->empty()) return 0;
  const trajrt::Scene view = (*scenes)[0].scene();
  if (view.num_agents == 0) return 0;
  trajrt::PredictRequest req;
  req.num_samples = 2;
  const trajrt::AgentTrack& a = view.agents[0];
  (void)s.predictor->predict(view, a.first_timestep + a.num_steps - 1, req, s.out);
  return 0;
}
