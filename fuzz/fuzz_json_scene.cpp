// libFuzzer target: the JSON scene reader (parse_json_scene, docs/scene_format.md) on
// arbitrary text, then scene_to_json -> parse again (the round trip must read back),
// and a predict() with the eth_vel model (or int_ee_me for scenes with a map) at the
// middle timestep. A map's data_file resolves against $TRAJRT_FUZZ_JSON_DIR
// (tools/fuzz.sh puts small map files there), else a folder that does not exist.
// Seeds: tests/data/eth_t137_scene.json and fuzz/seeds/json.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "fuzz_common.h"
#include "json_scene_reader.h"
#include "trajrt/predictor.h"

namespace {
using trajrt::fuzz::ModelRunner;
struct State {
  std::string base_dir;
  ModelRunner ped{"eth_vel", 32, 16}, nus{"int_ee_me", 32, 16};
  State() {
    const char* dir = std::getenv("TRAJRT_FUZZ_JSON_DIR");
    base_dir = dir && *dir ? dir : "/nonexistent-trajrt-fuzz";
  }
};
State& state() {
  static State s;
  return s;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  State& s = state();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto scene = trajrt::data::parse_json_scene(text, s.base_dir, "fuzz.json");
  if (!scene.ok()) return 0;
  // Round trip: what we write, we read back, with the same agents.
  const std::string again = trajrt::data::scene_to_json(*scene, "");
  if (!scene->has_map) {
    auto back = trajrt::data::parse_json_scene(again, s.base_dir, "again.json");
    if (!back.ok() || back->agents.size() != scene->agents.size()) {
      std::fprintf(stderr, "round trip failed: %s\n", back.ok() ? "agent count" : back.status().message().c_str());
      std::abort();
    }
  }
  ModelRunner& r = scene->has_map ? s.nus : s.ped;
  trajrt::PredictRequest req;
  req.all_modes = true;
  req.num_samples = 1;
  (void)r.predictor->predict(scene->scene(), scene->timesteps / 2, req, r.out);
  if (scene->timesteps > 0) (void)r.predictor->predict(scene->scene(), scene->timesteps - 1, req, r.out);
  return 0;
}
