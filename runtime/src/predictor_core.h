// PredictorCore: what the offline Predictor and the online predictor's incremental encoder
// set up and hold the same way: the kernel path, one AgentRuntime per model agent type
// (its encoder and Unicycle initializer executors and role bindings), one DecoderRollout
// per decoder thread with the WorkerPool that runs them, and one 64-byte aligned arena
// that every executor and rollout works in. The two predictors differ only in the encoder
// graph they give prepare_agent() (the model's, or its one-step rewrite) and in where the
// encoder inputs come from.
//
// Use, at create, in this order: check_supported, select_kernels, prepare_agent for every
// agent type, prepare_decoders, (the offline Predictor) prepare_encoder_workers,
// allocate_arena; each returns the first error
// (docs/error_policy.md, "Create"). Allocation: these calls only; after them the
// predictors run on what they hold without allocating.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "agent_runtime.h"
#include "decoder_rollout.h"
#include "encoder_workers.h"
#include "trajrt/kernels/kernel_table.h"
#include "trajrt/model.h"
#include "trajrt/precision.h"
#include "worker_pool.h"

namespace trajrt::detail {

// The decoder workers' options, as PredictorOptions and OnlineOptions both give them.
struct DecoderSetup {
  int threads = 1;
  int spin_us = 0;
  size_t tile_rows = 0;
  Precision precision = Precision::fp32;  // asked for; `PredictorCore::precision` is what runs
};

class PredictorCore {
 public:
  PredictorCore() = default;
  ~PredictorCore();
  PredictorCore(const PredictorCore&) = delete;
  PredictorCore& operator=(const PredictorCore&) = delete;

  // What this runtime implements of a valid model's hyperparameters (unsupported otherwise).
  static Status check_supported(const Hyperparameters& h);

  // What this runtime implements of a valid agent graph: at most kMaxEdgeTypes edge types.
  static Status check_agent_supported(const AgentModel& def);

  // The kernel path named (nullptr: the fastest this CPU runs), or unsupported.
  Status select_kernels(const char* kernel_path);

  // agents[ai] (agents sized once before: a prepared executor must not move): prepares the encoder executor on
  // `encoder` (the model's agent graph or a rewrite of it) and the Unicycle initializer for `max_rows` rows, binds
  // every graph's role values, and reserves the batch (check_agent_supported first).
  Status prepare_agent(size_t ai, const AgentModel& def, const GraphDef& encoder, const Hyperparameters& h,
                       size_t max_rows);

  // The worker pool and one decoder rollout per thread, after every prepare_agent.
  Status prepare_decoders(const DecoderSetup& setup, const Hyperparameters& h);

  // The encoders' executors on the pool's threads (encoder_workers.h), after prepare_decoders.
  Status prepare_encoder_workers();

  // One zeroed block for every executor and rollout, each region 64-byte aligned, and binds
  // them to it; after prepare_decoders.
  Status allocate_arena();
  size_t arena_bytes() const { return arena_bytes_; }

  const kernels::KernelTable* k = nullptr;
  std::vector<AgentRuntime> agents;      // per model agent type
  std::vector<DecoderRollout> rollouts;  // one per decoder thread
  std::unique_ptr<WorkerPool> pool;
  EncoderWorkers encoder_workers;         // none unless prepare_encoder_workers()
  std::vector<int> mode_order;            // [K^N] scratch for mode selection
  Precision precision = Precision::fp32;  // the decoder step's, after the fallback (choose_precision)
  std::string precision_note;             // why bf16 was asked for and fp32 runs, else empty

 private:
  // f(region) for every executor and rollout that works in the arena, in arena order.
  template <class F>
  void for_each_region(F f);

  unsigned char* arena_ = nullptr;
  size_t arena_bytes_ = 0;
};

}  // namespace trajrt::detail
