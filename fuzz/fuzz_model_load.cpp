// libFuzzer target: Model::load_from_bytes on arbitrary bytes. A file that passes
// every load-time check is then run: Predictor::create with small options and one
// predict() (most likely + all modes + 2 samples) on a small valid scene, so
// semantically odd but accepted models (shapes, graphs, NaN weights) reach the
// executor, the decoder and the dynamics too.
// Seeds: the converted models (tools/fuzz.sh copies them into the corpus).
#include <cstddef>
#include <cstdint>

#include "fuzz_common.h"
#include "trajrt/predictor.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  auto model = trajrt::Model::load_from_bytes(data, size);
  if (!model.ok()) return 0;
  const trajrt::Model& m = **model;
  if (m.hyperparameters.prediction_horizon > 100 || m.hyperparameters.maximum_history_length > 100) return 0;
  trajrt::fuzz::predict_once(*model);
  return 0;
}
