// Predictor: runs a loaded model on scenes, without touching the heap.
//
//   auto model = trajrt::Model::load("eth_vel.trajrt");          // Result<shared_ptr<const Model>>
//   auto predictor = trajrt::Predictor::create(*model, {.max_agents = 256});
//   trajrt::Prediction out = predictor->make_prediction();
//   trajrt::Status s = predictor->predict(scene, t, request, out);
//
// What it does per predict(): builds the spatio-temporal graph of the scene at
// t (edge scaling from the model's addition/removal filters), the standardized
// node and neighbour histories of every agent of a predicted type that has at
// least minimum_history_length steps of history, runs each agent type's
// encoder graph from the model file as one batch, p(z|x), then the decoder
// step graph over rows = agents x latent modes (or samples) in tiles, and the
// dynamics.
//
// Memory: create() plans one arena from the options and the model's graphs
// (liveness-based reuse between values) and allocates it, plus every scratch
// buffer. predict() allocates nothing. make_prediction() allocates the output
// buffers (call it once, reuse the Prediction).
//
// Errors: predict() returns a non-ok Status for a scene it cannot run (NaN or
// infinite states, unknown agent type, wrong state size, duplicate ids,
// more agents or neighbours than the options allow, dt mismatch) and stays
// usable; the Prediction then holds no agents.
//
// Thread-safety: one predict() at a time per Predictor (it owns its arena);
// use one Predictor per thread. Several Predictors may share one Model.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "trajrt/model.h"
#include "trajrt/precision.h"
#include "trajrt/prediction.h"
#include "trajrt/scene.h"
#include "trajrt/status.h"

namespace trajrt {

struct PredictorOptions {
  size_t max_agents = 256;    // agents in a scene (all types, neighbours included)
  size_t max_neighbors = 64;  // neighbours of one agent across its edge types
  int max_samples = 2000;     // PredictRequest::num_samples limit
  int threads = 1;            // decoder threads, the caller included (see docs/performance.md)
  // Rows (agent x mode/sample) one decoder pass holds. 64: at 128 hidden units a tile's
  // per-step data (h, the gates, the hoisted input, about 3.5 kB a row) and the recurrent
  // weights stay in one core's L2; 256-row tiles spilled and were 2-10 % slower on 2 threads.
  size_t decoder_tile_rows = 64;
  // How long an idle decoder thread spins before it parks (microseconds). Spinning hands
  // back-to-back calls over without a wake-up; 0 parks at once, for callers that care more
  // about CPU use than about that latency.
  int spin_us = 300;
  // Kernel path: nullptr picks the fastest this CPU runs ("avx512", "avx2", "scalar");
  // naming one forces it (refused when the CPU lacks it). Every path matches the goldens.
  const char* kernel_path = nullptr;
  // The decoder's recurrent product (trajrt/precision.h). bf16 needs a kernel path with
  // the bf16 product ("avx512" on a CPU with avx512_bf16, or "scalar", its emulation);
  // elsewhere the predictor runs fp32: precision() says which, precision_note() why.
  Precision precision = Precision::fp32;
};

class TRAJRT_API Predictor {
 public:
  static Result<std::unique_ptr<Predictor>> create(std::shared_ptr<const Model> model, const PredictorOptions& options);
  ~Predictor();
  Predictor(const Predictor&) = delete;
  Predictor& operator=(const Predictor&) = delete;

  // Predicts every agent of a predicted type present at scene timestep t.
  Status predict(const Scene& scene, int t, const PredictRequest& request, Prediction& out);

  // Output buffers sized for this predictor's capacity.
  Prediction make_prediction() const;

  const Model& model() const { return *model_; }
  const PredictorOptions& options() const { return options_; }
  // Bytes of the working arena planned at creation.
  size_t arena_bytes() const;
  // The kernel path in use ("avx512", "avx2" or "scalar").
  const char* kernel_path() const;
  // The precision the decoder runs (options.precision, or fp32 where bf16 is unavailable).
  Precision precision() const;
  // Empty, or one line saying that bf16 was asked for and fp32 runs instead, and why.
  const std::string& precision_note() const;

  struct TRAJRT_HIDDEN Impl;

 private:
  Predictor(std::shared_ptr<const Model> model, const PredictorOptions& options);
  std::shared_ptr<const Model> model_;
  PredictorOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace trajrt
