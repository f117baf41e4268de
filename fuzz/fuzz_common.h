// Helpers shared by the fuzz targets: where the converted models are, and a small
// valid scene for any model (so a fuzzed model that loads is also run).
#pragma once

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "owned_scene.h"
#include "trajrt/model_graph.h"
#include "trajrt/predictor.h"

namespace trajrt::fuzz {

// TRAJRT_FUZZ_MODELS (set by tools/fuzz.sh), else the build's models/ folder.
inline std::string models_dir() {
  const char* env = std::getenv("TRAJRT_FUZZ_MODELS");
  return env && *env ? env : TRAJRT_FUZZ_DEFAULT_MODELS_DIR;
}

// Loads models_dir()/name.trajrt or aborts (a fuzz run without its model is misconfigured).
std::shared_ptr<const Model> load_model_or_die(const std::string& name);

// A model with a predictor sized for small fuzzed scenes and its output, made once per
// process (as a static) by the targets that predict what they read.
struct ModelRunner {
  std::shared_ptr<const Model> model;
  std::unique_ptr<Predictor> predictor;
  Prediction out;
  ModelRunner(const char* name, size_t max_agents, size_t max_neighbors);
};

// A few agents of every node type the model predicts, walking in a line for `steps`
// steps (state rows of each type's layout), plus the robot when the model has one
// (extended `horizon` steps past the end) and a small map when an agent type encodes
// one. Valid for a model that loaded: predict at t = steps - 1.
data::OwnedScene small_scene(const Model& model, int steps);

// What the model targets do with a file that loaded: Predictor::create with small options
// (16 agents, 2 samples, 16-row tiles) and one predict of small_scene (most likely, all
// modes, 2 samples). Statuses are ignored: only a crash or a sanitizer report is a finding.
void predict_once(const std::shared_ptr<const Model>& model);

}  // namespace trajrt::fuzz
